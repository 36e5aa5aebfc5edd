//! The upload check's fast path: would [`plain_line`] accept this line? — answered without
//! converting the sensor values.
//!
//! The server checks every uploaded recording in full while it streams in (a malformed file is
//! refused before anything is registered), but the check keeps only the number of samples and
//! the first and last time. Converting nine sensor values per line that nobody reads was ~40 %
//! of the server's CPU during a 24-hour upload (`perf`, session 5) on a machine whose two cores
//! the upload fills. This module classifies the line's bytes sixteen at a time (the safe `wide`
//! crate: compares and `movemask`, no `unsafe` in this workspace), checks the plain-decimal
//! grammar on the resulting bit masks, and converts only the timestamp.
//!
//! **Contract** (`tests::accepted_lines_are_plain_lines`): whenever [`plain_line_check`]
//! returns `Some((t, len))`, [`plain_line`] returns `Some(len)` with `t` as its first value,
//! bit for bit. A line it refuses goes through the reader's usual paths, so the check accepts
//! and refuses exactly the lines a full read does, with the same messages. It refuses, beside
//! everything [`plain_line`] refuses, lines longer than 127 bytes and fields longer than 15
//! bytes (which [`plain_line`] may still accept: those just take the slower path).
//!
//! The grammar on masks (bit `i` = byte `i` of the line; `content` = the bytes before `\r\n`
//! or `\n`): every content byte is a digit, `,`, `.` or `-`; there are `n − 1` commas; a `-` is
//! only at a field start; no field has two dots (carry trick: adding the digit mask to the
//! dots shifted by one runs each dot's carry through the digits after it, and it must not land
//! on another dot); no field is without digits (the same trick from each field start through
//! `-` and `.`: it must not land on a separator); no field has 16 or more bytes (no run of 16
//! non-comma bits). Such a field has one optional leading `-`, digits with at most one `.`,
//! and 1 to 15 digits: exactly a field [`plain_line`] converts.
//!
//! Why not SWAR on `u64` words: five byte classes over 128 bytes would be ~80 word operations
//! before any grammar; SSE2 does each class of 16 bytes in one compare.
//!
//! [`plain_line`]: super::plain_decimal::plain_line

use super::plain_decimal::{LINE_WINDOW, first_field_value};
use wide::u8x16;

/// Bytes classified per SIMD vector.
const LANES: usize = 16;
/// Vectors always classified: a canonical line of a day recording is 60–85 bytes.
const FIRST_VECTORS: usize = 6;
/// Vectors at most: a line is checked here only if its `\n` is among the first 128 bytes.
const MAX_VECTORS: usize = 8;

/// Bit masks of byte classes over the first `16 · vectors` bytes of a line.
#[derive(Default)]
struct Masks {
    newline: u128,
    comma: u128,
    dot: u128,
    minus: u128,
    /// Anything but a digit, `,`, `.` or `-` (`\n` and `\r` included).
    other: u128,
}

impl Masks {
    /// Adds the classes of bytes `16k .. 16k + 16` of `w`.
    #[inline(always)]
    fn classify(&mut self, w: &[u8; LINE_WINDOW], k: usize) {
        let bytes: [u8; LANES] = match w[k * LANES..(k + 1) * LANES].try_into() {
            Ok(b) => b,
            Err(_) => return, // never: `k < MAX_VECTORS` and 16 · 8 < LINE_WINDOW
        };
        let x = u8x16::new(bytes);
        let eq = |c: u8| x.simd_eq(u8x16::splat(c));
        let (newline, comma, dot, minus) = (eq(b'\n'), eq(b','), eq(b'.'), eq(b'-'));
        // A digit is a byte whose distance above '0' (wrapping) is at most 9.
        let above_zero = x - u8x16::splat(b'0');
        let digit = above_zero.min(u8x16::splat(9)).simd_eq(above_zero);
        let known = digit | comma | dot | minus;
        let at = (k * LANES) as u32;
        let bits = |v: u8x16| u128::from(v.to_bitmask()) << at;
        self.newline |= bits(newline);
        self.comma |= bits(comma);
        self.dot |= bits(dot);
        self.minus |= bits(minus);
        self.other |= bits(!known);
    }
}

/// Checks that the line at the start of `b` is one that `plain_line(b, n, ..)` accepts, and
/// returns its first field's value (the timestamp) and the bytes consumed including the line
/// end. `None` when the line must take the reader's usual path (see the module documentation).
#[inline]
pub(crate) fn plain_line_check(b: &[u8], n: usize) -> Option<(f64, usize)> {
    let w = b.first_chunk::<LINE_WINDOW>()?;
    if !(1..=10).contains(&n) {
        return None;
    }
    let mut m = Masks::default();
    for k in 0..FIRST_VECTORS {
        m.classify(w, k);
    }
    if m.newline == 0 {
        for k in FIRST_VECTORS..MAX_VECTORS {
            m.classify(w, k);
        }
        if m.newline == 0 {
            return None;
        }
    }
    let newline_at = m.newline.trailing_zeros(); // ≤ 127
    let mut content_len = newline_at;
    let other = m.other & ((1u128 << newline_at) - 1);
    if other != 0 {
        // The only other byte allowed is a `\r` right before the `\n`.
        if newline_at == 0 || other != 1u128 << (newline_at - 1) || w[(newline_at - 1) as usize] != b'\r' {
            return None;
        }
        content_len -= 1;
    }
    let content = (1u128 << content_len) - 1;
    let comma = m.comma & content;
    let dot = m.dot & content;
    let minus = m.minus & content;
    if comma.count_ones() as usize != n - 1 {
        return None;
    }
    let starts = (comma << 1) | 1;
    let ends = comma | (1u128 << content_len);
    let digit = content & !(comma | dot | minus);
    let sign_or_dot = dot | minus;
    let minus_inside = minus & !starts;
    let second_dot = (dot << 1).wrapping_add(digit) & !digit & dot;
    let no_digit = starts.wrapping_add(sign_or_dot) & !sign_or_dot & ends;
    let in_field = content & !comma;
    let run2 = in_field & (in_field >> 1);
    let run4 = run2 & (run2 >> 2);
    let run8 = run4 & (run4 >> 4);
    let run16 = run8 & (run8 >> 8);
    if (minus_inside | second_dot | no_digit | run16) != 0 {
        return None;
    }
    Some((first_field_value(w)?, newline_at as usize + 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::plain_decimal::plain_line;
    use proptest::prelude::*;

    /// `plain_line_check` on `line` followed by enough bytes for a line window, and whether
    /// the contract holds against `plain_line` on the same bytes.
    fn check(line: &[u8], n: usize) -> Option<(f64, usize)> {
        let mut padded = line.to_vec();
        padded.extend(std::iter::repeat_n(b'x', 600));
        let got = plain_line_check(&padded, n);
        if let Some((t, len)) = got {
            let mut v = [0.0; 10];
            assert_eq!(
                plain_line(&padded, n, &mut v),
                Some(len),
                "accepted, but plain_line refuses {:?}",
                String::from_utf8_lossy(line)
            );
            assert_eq!(t.to_bits(), v[0].to_bits(), "{:?}", String::from_utf8_lossy(line));
        }
        got
    }

    /// Would `plain_line` accept it (same padding)?
    fn full(line: &[u8], n: usize) -> Option<usize> {
        let mut padded = line.to_vec();
        padded.extend(std::iter::repeat_n(b'x', 600));
        plain_line(&padded, n, &mut [0.0; 10])
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        /// Random lines from the CSV alphabet (every grammar mistake in reach): whatever the
        /// check accepts, `plain_line` accepts with the same length and timestamp.
        #[test]
        fn accepted_lines_are_plain_lines(line in "[-0-9.,\r\n ex]{0,150}", n in 1usize..=10) {
            check(line.as_bytes(), n);
        }

        /// Lines close to valid ones (mostly digits, a few signs, dots and commas).
        #[test]
        fn near_valid_lines_are_plain_lines(line in "([0-9]{1,4}[-.,]?){1,30}(\r?\n)?", n in 1usize..=10) {
            check(line.as_bytes(), n);
        }

        /// Sample lines of 7 to 10 fields with fields of at most 15 bytes and lines under 128
        /// bytes — what loggers write: the check accepts exactly what `plain_line` accepts.
        #[test]
        fn sample_lines_are_checked_fast(fields in proptest::collection::vec((any::<bool>(), "[0-9]{0,7}", proptest::option::of("[0-9]{0,6}")), 7..=10), crlf in any::<bool>(), tail in "[-0-9.,\n]{0,20}") {
            let n = fields.len();
            let mut line = fields.iter().map(|(neg, i, f)| format!("{}{}{}", if *neg { "-" } else { "" }, i, f.as_ref().map(|f| format!(".{f}")).unwrap_or_default())).collect::<Vec<_>>().join(",");
            line.push_str(if crlf { "\r\n" } else { "\n" });
            prop_assume!(line.len() <= 128);
            let len = line.len();
            line.push_str(&tail);
            let got = check(line.as_bytes(), n).map(|(_, l)| l);
            prop_assert_eq!(got, full(line.as_bytes(), n), "{:?}", line);
            if let Some(l) = got {
                prop_assert_eq!(l, len);
            }
        }
    }

    #[test]
    fn typical_lines_are_accepted() {
        let line = b"0.160,1.0335,-0.0195,0.0468,2.317,-0.488,-0.061,-36.20,-24.70,-18.90\n";
        assert_eq!(check(line, 10), Some((0.16, line.len())));
        assert_eq!(check(b"12.5,-.5,5.,0,1,2,3\r\n", 7), Some((12.5, 21)));
        // 127 bytes of content: the longest line checked here.
        let long = format!("{}\n", ["123456789.12345"; 8].join(","));
        assert_eq!(long.len(), 128);
        assert_eq!(check(long.as_bytes(), 8).map(|r| r.1), Some(128));
    }

    #[test]
    fn grammar_mistakes_are_refused() {
        for (line, n) in [
            (&b"1,2,3"[..], 3),
            (b"1,2\n", 3),
            (b"1,2,3,4\n", 3),
            (b"1,2,3\r", 3),
            (b"1,,3\n", 3),
            (b",2,3\n", 3),
            (b"1,2,\n", 3),
            (b"1,2 ,3\n", 3),
            (b"1,2,3 \n", 3),
            (b"1,2,3\r\r\n", 3),
            (b"1\r,2,3\n", 3),
            (b"1,-,3\n", 3),
            (b"1,.,3\n", 3),
            (b"1,-.,3\n", 3),
            (b"1,2-,3\n", 3),
            (b"1,--2,3\n", 3),
            (b"1,1.2.3,3\n", 3),
            (b"1,1..3,3\n", 3),
            (b"1,1e3,3\n", 3),
            (b"1,+1,3\n", 3),
            (b"1,1234567890123456,3\n", 3),
            (b"\n", 1),
            (b"\r\n", 1),
        ] {
            assert_eq!(check(line, n), None, "{:?}", String::from_utf8_lossy(line));
        }
    }

    #[test]
    fn lines_the_full_path_takes_are_left_to_it() {
        // Accepted by plain_line, refused here: a 16-byte field and a line of 128+ bytes.
        let wide_field = b"1,-123456789.12345,3\n";
        assert!(full(wide_field, 3).is_some());
        assert_eq!(check(wide_field, 3), None);
        let long = format!("{}\n", ["123456789.123456"; 8].join(","));
        assert!(full(long.as_bytes(), 8).is_some());
        assert_eq!(check(long.as_bytes(), 8), None);
        // Too close to the end of the buffer for a line window.
        assert_eq!(plain_line_check(b"1,2,3\n", 3), None);
    }
}
