//! Participant codes and cohort names as people type them: one spelling for one name.
//!
//! A code is how a researcher finds a participant's data, and how two sites' exports are
//! joined. `P1` with a zero-width space, with a right-to-left override, in full-width letters
//! (`Ｐ１`) or with a Cyrillic `Р` looks like `P1` on every screen and is another participant
//! to the database: turns uploaded under it are silently missing from `P1`'s laterality. So:
//!
//! - the text is normalised to NFC (one encoding of `é`, whichever keyboard typed it);
//! - control, format (zero-width, bidi), private-use, surrogate and unassigned characters are
//!   refused, and so are spaces other than U+0020 (no space at all in a participant code);
//! - compatibility characters that stand for a plainer one (full-width, superscripts,
//!   ligatures: everything NFKC changes) are refused, naming the plain character to type;
//! - one text mixes no scripts (UTS #39 mixed-script detection: Latin `P` with a Cyrillic `1`
//!   look-alike is refused; Japanese kana with Han is one script set and allowed);
//! - a new name whose UTS #39 confusable skeleton equals an existing one's (`P1` / `Р1`,
//!   `P0I` / `POl`) is refused by the caller with 409, naming the existing one.
//!
//! Every refusal names the field, the 1-based character position in the text as sent, the
//! code point and why (422 `invalid-value`). Nothing is silently changed except the NFC form.

use crate::error::ApiError;
use unicode_normalization::UnicodeNormalization;
use unicode_properties::{GeneralCategory, GeneralCategoryGroup, UnicodeGeneralCategory};
use unicode_security::MixedScript;
use unicode_security::mixed_script::AugmentedScriptSet;

/// What a name may contain besides letters, digits, marks, punctuation and symbols.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spaces {
    /// Participant codes: pseudonyms, no spaces (so that real names are not typed in by habit).
    None,
    /// Cohort names: single U+0020 spaces inside the name, none at either end.
    Inner,
}

/// Checks a name typed by a person and returns its NFC form, or a 422 naming the field, the
/// character position (1-based, in the text as sent) and the reason.
pub fn normalize(field: &str, raw: &str, spaces: Spaces, max_chars: usize) -> Result<String, ApiError> {
    let refuse = |pos: usize, reason: String| Err(ApiError::invalid_value(field, format!("character {pos}: {reason}")));
    for (i, c) in raw.chars().enumerate() {
        let pos = i + 1;
        let cp = format!("U+{:04X}", c as u32);
        match c.general_category_group() {
            GeneralCategoryGroup::Other => {
                let what = match c.general_category() {
                    GeneralCategory::Control => "a control character",
                    GeneralCategory::Format => "an invisible format character (zero-width or text-direction)",
                    GeneralCategory::PrivateUse => "a private-use character",
                    GeneralCategory::Surrogate => "a surrogate",
                    _ => "an unassigned code point",
                };
                return refuse(pos, format!("{cp} is {what}; remove it"));
            }
            GeneralCategoryGroup::Separator => {
                if c != ' ' {
                    return refuse(pos, format!("{cp} is a space look-alike; type a plain space"));
                }
                if spaces == Spaces::None {
                    return refuse(pos, "a space; a code is one word".into());
                }
            }
            _ => {}
        }
        let canonical: String = std::iter::once(c).nfc().collect();
        let compatible: String = std::iter::once(c).nfkc().collect();
        if canonical != compatible {
            return refuse(
                pos,
                format!(
                    "{cp} '{c}' is a compatibility form (full-width, superscript, ligature …) of '{compatible}'; type '{compatible}'"
                ),
            );
        }
    }
    let text: String = raw.nfc().collect();
    if text.is_empty() {
        return Err(ApiError::invalid_value(field, "must not be empty".to_string()));
    }
    if spaces == Spaces::Inner {
        if text.starts_with(' ') || text.ends_with(' ') {
            return Err(ApiError::invalid_value(
                field,
                "begins or ends with a space".to_string(),
            ));
        }
        if let Some(i) = text.find("  ") {
            let pos = text[..i].chars().count() + 2;
            return refuse(pos, "two spaces in a row".into());
        }
    }
    let n = text.chars().count();
    if n > max_chars {
        return Err(ApiError::invalid_value(
            field,
            format!("{n} characters; at most {max_chars}"),
        ));
    }
    if !text.as_str().is_single_script() {
        // The first character whose scripts share none with those before it.
        let mut set = AugmentedScriptSet::default();
        for (i, c) in text.chars().enumerate() {
            let mut next = set;
            next.intersect_with(AugmentedScriptSet::for_char(c));
            if next.is_empty() {
                return refuse(
                    i + 1,
                    format!(
                        "U+{:04X} '{c}' is of another script than the characters before it (mixed scripts look alike: Latin 'P' and Cyrillic 'Р')",
                        c as u32
                    ),
                );
            }
            set = next;
        }
    }
    Ok(text)
}

/// The UTS #39 confusable skeleton: two names that look the same on screen have the same one.
pub fn skeleton(name: &str) -> String {
    unicode_security::skeleton(name).collect()
}

/// The first of `existing` that looks like `name` without being it (same skeleton).
pub fn confusable_with<'a>(name: &str, existing: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let s = skeleton(name);
    existing.into_iter().find(|e| *e != name && skeleton(e) == s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn detail(r: Result<String, ApiError>) -> String {
        match r {
            Err(ApiError::InvalidValue { detail, .. }) => detail,
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn plain_names_pass_and_are_nfc() {
        assert_eq!(normalize("code", "P1", Spaces::None, 64).unwrap(), "P1");
        assert_eq!(normalize("code", "Zoë-07", Spaces::None, 64).unwrap(), "Zoë-07");
        // e + combining acute becomes é (one code point).
        assert_eq!(normalize("code", "Jose\u{301}", Spaces::None, 64).unwrap(), "Jos\u{e9}");
        assert_eq!(
            normalize("name", "Parkinson patients", Spaces::Inner, 200).unwrap(),
            "Parkinson patients"
        );
        assert_eq!(normalize("name", "患者さん", Spaces::Inner, 200).unwrap(), "患者さん");
        assert_eq!(normalize("name", "Группа 1", Spaces::Inner, 200).unwrap(), "Группа 1");
    }

    #[test]
    fn invisible_and_look_alike_characters_are_refused_with_their_position() {
        for (raw, pos, says) in [
            ("P\u{0}1", 2, "control"),
            ("P\u{200B}1", 2, "format"),
            ("\u{202E}P1", 1, "format"),
            ("P1\u{FEFF}", 3, "format"),
            ("\u{FF30}\u{FF11}", 1, "type 'P'"),
            ("P\u{00B9}", 2, "type '1'"),
            ("P\u{A0}1", 2, "space look-alike"),
            ("P 1", 2, "one word"),
            ("\u{420}1a", 3, "another script"),
            ("P\u{E000}", 2, "private-use"),
        ] {
            let d = detail(normalize("code", raw, Spaces::None, 64));
            assert!(d.contains(&format!("character {pos}:")), "{raw:?}: {d}");
            assert!(d.contains(says), "{raw:?}: {d}");
            assert!(d.starts_with("code:"), "{raw:?}: {d}");
        }
        assert!(detail(normalize("name", " A", Spaces::Inner, 200)).contains("space"));
        assert!(detail(normalize("name", "A  B", Spaces::Inner, 200)).contains("character 3"));
        assert!(detail(normalize("code", "", Spaces::None, 64)).contains("empty"));
        assert!(detail(normalize("code", &"x".repeat(65), Spaces::None, 64)).contains("at most 64"));
    }

    #[test]
    fn confusables_are_found() {
        // Cyrillic Er, and digit one against lowercase L.
        assert_eq!(confusable_with("\u{420}1", ["P1", "P2"]), Some("P1"));
        assert_eq!(confusable_with("Pl", ["P1"]), Some("P1"));
        assert_eq!(confusable_with("P1", ["P1", "P2"]), None);
        assert_eq!(confusable_with("P3", ["P1", "P2"]), None);
    }
}
