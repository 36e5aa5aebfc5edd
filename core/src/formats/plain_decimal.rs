//! The fast path of the canonical CSV reader: lines made only of plain decimals.
//!
//! Almost every field a logger or `rotometer convert` writes is a plain decimal — optional `-`,
//! digits, optional `.` and digits (`19.760`, `-0.0273`, `-36.30`). Such a field with at most
//! 15 digits is an exact integer `m < 2^53` divided by an exact power of ten `10^e`, and one
//! IEEE division of two exact operands is correctly rounded: the result is the same `f64` that
//! `fast-float2` (also correctly rounded) returns, bit for bit (Clinger's fast path;
//! `tests::agrees_with_fast_float` checks it on random fields).
//!
//! The line is scanned once, byte by byte, accumulating the digits of each field as it goes: no
//! per-field `memchr` (whose set-up cost dominates on 6-byte fields), no trimming, no UTF-8
//! check. The digit loops are written out as 16 steps reading a 40-byte window at constant
//! offsets ([`digits_unrolled`]): no index to increment and compare and no bounds check per
//! byte, and each step's exit is its own branch, learnt per column. The 7- and 10-column lines
//! have their fields written out too (no field counter). Session 4, on a 300 000-line slice of
//! the bench day under `valgrind --tool=cachegrind` (exact instruction counts, immune to this
//! machine's speed drift): the whole `analyze` went from 750 M to 633 M instructions, the parse
//! from ~1 200 to ~815 per line. Session 5: a line with 512 bytes ahead in the buffer reads its
//! fields from that window with masked field starts (see [`FIELD_START_LIMIT`]), one bounds
//! check per line instead of two per field: 548 M → 533 M instructions on the same slice, the
//! parse ~745 → ~697 per line (`bench --child same`). Also tried: a per-column field shape (integer
//! digits, dot, decimals, learnt from the column's last field; 89–100 % of fields repeat it)
//! checked with one 8-byte load and word operations, digits converted by Lemire's method, the
//! next field's start taken from the shape rather than from the loaded bytes. Bit-identical,
//! but 608 M → 651 M instructions on the same slice: the check and conversion are ~35
//! instructions a field, the byte steps ~30–35 for these 4–5-digit fields, and the word
//! constants took registers the rest of the line needed. Not kept.
//!
//! Tried and measured slower here (the crate forbids `unsafe`, so no SIMD intrinsics): SWAR —
//! eight bytes per `u64` — both per field (digit counting and Lemire's 8-digit conversion;
//! its chain from one field's end to the next field's start is longer than the byte loop's)
//! and per line (bit maps of `,` `.` `-`, then fields by bit tricks; ~2× the
//! instructions of the byte loop). Also real SIMD through the safe `wide` crate:
//! five 16-byte compares + `movemask` give the line's `,` `.` `-` `\n` and digit masks, the
//! field ends and dots come out of the masks, and each field's integer and fraction parts are
//! converted branch-free by Lemire's method from 8-byte loads — every field independent of the
//! previous one's length. Bit-identical (proptests against this loop), but the parse alone took
//! 0.87–1.10 s against this loop's 0.62–0.68 s on the bench day, alternating runs: ~110
//! instructions per field (u128 mask arithmetic, length checks) against the loop's ~8 per byte,
//! whose branches the predictor learns per column. Not kept.
//!
//! Anything else — exponents, `+`, blanks, `inf`, empty or malformed fields, a wrong number of
//! fields, a line cut by the end of the read buffer — makes [`plain_line`] return `None`, and
//! the reader parses that line with its general path, which reports errors exactly as before.

/// Most digits a field may have here: `10^15 < 2^53`, so the mantissa is exact.
const MAX_DIGITS: usize = 15;

/// Exact powers of ten as `f64` (every `10^e` with `e ≤ 22` is representable exactly), and
/// their negatives: `POW10[neg][e] = ±10^e`.
const POW10: [[f64; 23]; 2] = {
    let mut t = [[0.0; 23]; 2];
    let mut p = 1.0;
    let mut e = 0;
    while e < 23 {
        t[0][e] = p;
        t[1][e] = -p;
        p *= 10.0;
        e += 1;
    }
    t
};

/// `±m / 10^decimals`, exact operands (`m < 2^53`, `decimals ≤ 22`): correctly rounded.
#[inline(always)]
fn signed(m: u64, decimals: usize, neg: bool) -> f64 {
    // `m < 2^53` fits i64; the signed conversion is one instruction, the unsigned one several.
    // The sign comes with the divisor: IEEE division is symmetric in sign, so `m / −10^e` is
    // exactly `−(m / 10^e)` (and −0.0 for m = 0), with no branch (signs of successive fields
    // are unpredictable) and no bit operations on the result.
    m as i64 as f64 / POW10[neg as usize][decimals]
}

/// Reads decimal digits from `b[i..]` into `m`; returns the index after the last digit.
/// The general form, for a field too close to the end of the buffer for [`WINDOW`].
#[inline(always)]
fn digits(b: &[u8], mut i: usize, m: &mut u64) -> usize {
    while let Some(&c) = b.get(i) {
        let d = c.wrapping_sub(b'0');
        if d >= 10 {
            break;
        }
        *m = m.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    i
}

/// Reads up to 16 decimal digits from the start of `w` into `m`; returns how many (16 means
/// "16 or more", which [`MAX_DIGITS`] refuses).
///
/// Written out step by step rather than as a loop: every step reads a byte at a constant
/// offset, so there is no index to increment and compare and no bounds check — seven
/// instructions per digit against the loop's ten (`objdump` of the release build) — and each
/// step's exit is its own branch,
/// which the predictor learns per column (a column's digit count rarely changes).
#[inline(always)]
fn digits_unrolled(w: &[u8; 16], m: &mut u64) -> usize {
    macro_rules! step {
        ($k:literal) => {
            // Widened before the subtraction: no zero-extension after the test.
            let d = (w[$k] as u64).wrapping_sub(b'0' as u64);
            if d >= 10 {
                return $k;
            }
            *m = m.wrapping_mul(10).wrapping_add(d);
        };
    }
    step!(0);
    step!(1);
    step!(2);
    step!(3);
    step!(4);
    step!(5);
    step!(6);
    step!(7);
    step!(8);
    step!(9);
    step!(10);
    step!(11);
    step!(12);
    step!(13);
    step!(14);
    step!(15);
    16
}

/// Bytes a field needs after its start for [`plain_decimal_window`]: sign, 16 integer digits,
/// dot, 16 fraction digits, terminator (35), rounded up. Every field of a line with a
/// [`LINE_WINDOW`] has them.
const WINDOW: usize = 40;

/// A plain decimal at the start of `w`, its digits read by [`digits_unrolled`]: the same
/// result as [`plain_decimal_near_end`]. Returns the value and the field's length.
#[inline(always)]
fn plain_decimal_window(w: &[u8; WINDOW]) -> Option<(f64, usize)> {
    let neg = w[0] == b'-';
    let start = neg as usize;
    let mut m = 0u64;
    let int_digits = digits_unrolled(w[start..start + 16].try_into().ok()?, &mut m);
    let int_end = start + int_digits;
    let (end, decimals) = if w[int_end] == b'.' {
        let f = digits_unrolled(w[int_end + 1..int_end + 17].try_into().ok()?, &mut m);
        (int_end + 1 + f, f)
    } else {
        (int_end, 0)
    };
    let total = int_digits + decimals;
    if total == 0 || total > MAX_DIGITS {
        return None;
    }
    Some((signed(m, decimals, neg), end))
}

/// Parses a plain decimal starting at `b[i]`, with a bounds check per byte. Returns the value
/// and the index of the byte after it, or `None` when the field is not a plain decimal this
/// path converts exactly. For lines without a [`LINE_WINDOW`] ahead (the last few of a read
/// block) and for widths other than 7 and 10 (which only the tests give): out of line, so
/// that the field sites stay small.
#[cold]
#[inline(never)]
fn plain_decimal_near_end(b: &[u8], i: usize) -> Option<(f64, usize)> {
    let neg = b.get(i) == Some(&b'-');
    let start = i + neg as usize;
    let mut m = 0u64;
    let int_end = digits(b, start, &mut m);
    let (end, decimals) = if b.get(int_end) == Some(&b'.') {
        let e = digits(b, int_end + 1, &mut m);
        (e, e - int_end - 1)
    } else {
        (int_end, 0)
    };
    let total = (int_end - start) + decimals;
    if total == 0 || total > MAX_DIGITS {
        return None;
    }
    // `total ≤ 15` bounds `decimals` by 15 < POW10.len().
    Some((signed(m, decimals, neg), end))
}

/// The fields of a line of constant width: `fields!(sep, last, b, out; 0 1 …; k)` parses the
/// listed slots with `sep` (a field ended by `,`) and slot `k` with `last` (the field that
/// ends the line).
macro_rules! fields {
    ($sep:ident, $last:ident, $b:ident, $out:ident; $($k:literal)*; $end:literal) => {{
        let mut i = 0;
        $( i = $sep($b, i, &mut $out[$k])?; )*
        $last($b, i, &mut $out[$end])
    }};
}

/// Bytes a line needs in the buffer for the windowed path of [`plain_line`]: every field
/// start of an accepted line is below [`FIELD_START_LIMIT`], plus a field's [`WINDOW`], plus the
/// line end, rounded up to a power of two.
pub(super) const LINE_WINDOW: usize = 512;

/// Bound on the start of a field of a line the fast path accepts: an accepted field has at most
/// [`MAX_DIGITS`] digits, so with its sign, dot and separator at most 18 bytes, and the tenth
/// field starts at most 9 · 18 = 162 bytes into the line. Masking a field start with
/// `FIELD_START_LIMIT − 1` therefore never changes it, and lets the compiler see that every
/// read of that field stays inside the [`LINE_WINDOW`]: one bounds check per line instead of
/// two per field.
const FIELD_START_LIMIT: usize = 256;

/// Parses one line of exactly `n` (1..=10) plain decimal fields separated by `,` and ended by
/// `\n` or `\r\n`, starting at `b[0]`, into `out[..n]`. Returns the bytes consumed including
/// the line end, or `None` when the line must go through the general path.
///
/// The canonical widths (7 columns without a magnetometer, 10 with) have their field sequence
/// written out: each field's slot and whether it ends with `,` or the line end are constants,
/// so there is no field counter, slot index or per-field "is this the last one" test. Lines
/// with [`LINE_WINDOW`] bytes ahead in the buffer (all but the last few of a read block) read
/// their fields from that window without per-field bounds checks.
#[inline]
pub(crate) fn plain_line(b: &[u8], n: usize, out: &mut [f64; 10]) -> Option<usize> {
    if let Some(w) = b.first_chunk::<LINE_WINDOW>() {
        return match n {
            10 => fields!(separated_w, last_field_w, w, out; 0 1 2 3 4 5 6 7 8; 9),
            7 => fields!(separated_w, last_field_w, w, out; 0 1 2 3 4 5; 6),
            _ => any_line(b, n, out),
        };
    }
    match n {
        10 => fields!(separated, last_field, b, out; 0 1 2 3 4 5 6 7 8; 9),
        7 => fields!(separated, last_field, b, out; 0 1 2 3 4 5; 6),
        _ => any_line(b, n, out),
    }
}

/// The value of the first field of a line window, if it is a plain decimal (the upload
/// check's timestamp, [`super::line_check`]).
#[inline]
pub(super) fn first_field_value(w: &[u8; LINE_WINDOW]) -> Option<f64> {
    windowed_field(w, 0).map(|(v, _)| v)
}

/// The field starting at `i` of a line window: its value and the index after it.
#[inline(always)]
fn windowed_field(w: &[u8; LINE_WINDOW], i: usize) -> Option<(f64, usize)> {
    debug_assert!(i < FIELD_START_LIMIT);
    let i = i & (FIELD_START_LIMIT - 1);
    let (v, len) = plain_decimal_window(w[i..i + WINDOW].try_into().ok()?)?;
    // `len ≤ 17` for an accepted field (see FIELD_START_LIMIT): `j < LINE_WINDOW`.
    Some((v, (i + len) & (LINE_WINDOW - 1)))
}

/// [`separated`] on a line window.
#[inline(always)]
fn separated_w(w: &[u8; LINE_WINDOW], i: usize, slot: &mut f64) -> Option<usize> {
    let (v, j) = windowed_field(w, i)?;
    *slot = v;
    (w[j] == b',').then_some(j + 1)
}

/// [`last_field`] on a line window.
#[inline(always)]
fn last_field_w(w: &[u8; LINE_WINDOW], i: usize, slot: &mut f64) -> Option<usize> {
    let (v, j) = windowed_field(w, i)?;
    *slot = v;
    match w[j] {
        b'\n' => Some(j + 1),
        b'\r' if w[(j + 1) & (LINE_WINDOW - 1)] == b'\n' => Some(j + 2),
        _ => None,
    }
}

/// A field ended by `,`: stores it, returns where the next field starts.
#[inline(always)]
fn separated(b: &[u8], i: usize, slot: &mut f64) -> Option<usize> {
    let (v, j) = plain_decimal_near_end(b, i)?;
    *slot = v;
    (*b.get(j)? == b',').then_some(j + 1)
}

/// The field that ends the line (`\n` or `\r\n`): stores it, returns the bytes consumed.
#[inline(always)]
fn last_field(b: &[u8], i: usize, slot: &mut f64) -> Option<usize> {
    let (v, j) = plain_decimal_near_end(b, i)?;
    *slot = v;
    match *b.get(j)? {
        b'\n' => Some(j + 1),
        b'\r' if b.get(j + 1) == Some(&b'\n') => Some(j + 2),
        _ => None,
    }
}

/// [`plain_line`] for any other width, with a loop over the fields.
fn any_line(b: &[u8], n: usize, out: &mut [f64; 10]) -> Option<usize> {
    let mut i = 0;
    for slot in out.iter_mut().take(n.checked_sub(1)?) {
        i = separated(b, i, slot)?;
    }
    last_field(b, i, out.get_mut(n - 1)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The fast path on `line`: bytes consumed and values. Run three times — as given (the
    /// buffer ends with the line: the bounds-checked loop), followed by 200 bytes of `x` (the
    /// same loop with bytes after the line) and by 600 (the line has a [`LINE_WINDOW`]: the
    /// unrolled steps, no per-field bounds checks) — and all must agree; `x` ends any field and
    /// is no line end, as the end of the buffer is.
    fn both(line: &[u8], n: usize) -> Option<(usize, [f64; 10])> {
        let run = |pad: usize| {
            let mut padded = line.to_vec();
            padded.extend(std::iter::repeat_n(b'x', pad));
            let mut v = [0.0; 10];
            plain_line(&padded, n, &mut v).map(|c| (c, v))
        };
        let short = run(0);
        let bits = |r: &Option<(usize, [f64; 10])>| r.map(|(c, v)| (c, v.map(f64::to_bits)));
        for pad in [200, 600] {
            assert_eq!(
                bits(&short),
                bits(&run(pad)),
                "pad {pad}: {:?}",
                String::from_utf8_lossy(line)
            );
        }
        short
    }

    /// The value of field `s` alone (as a one-field line), both paths agreeing.
    fn one(s: &str) -> Option<f64> {
        let line = format!("{s}\n");
        both(line.as_bytes(), 1).map(|(_, v)| v[0])
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        /// Every field the fast path accepts converts to exactly fast-float's value.
        #[test]
        fn agrees_with_fast_float(neg in any::<bool>(), int in "[0-9]{0,9}", frac in proptest::option::of("[0-9]{0,12}")) {
            let n_digits = int.len() + frac.as_ref().map_or(0, String::len);
            let s = format!("{}{}{}", if neg { "-" } else { "" }, int, frac.map(|f| format!(".{f}")).unwrap_or_default());
            let want = fast_float2::parse::<f64, _>(s.as_bytes()).ok();
            match one(&s) {
                Some(v) => prop_assert_eq!(Some(v.to_bits()), want.map(f64::to_bits), "{}", s),
                None => prop_assert!(n_digits == 0 || n_digits > MAX_DIGITS, "{} refused", s),
            }
        }

        /// Random doubles printed with a few decimals (as writers do) round-trip identically.
        #[test]
        fn printed_values_agree(x in -1e6f64..1e6, d in 0usize..9) {
            let s = format!("{x:.d$}");
            let want = fast_float2::parse::<f64, _>(s.as_bytes()).unwrap();
            prop_assert_eq!(one(&s).map(f64::to_bits), Some(want.to_bits()), "{}", s);
        }

        /// Lines of random bytes from the CSV alphabet: accepted exactly when every field is a
        /// plain decimal and the count and line end are right, and then with fast-float's values.
        #[test]
        fn random_lines_agree_with_fast_float(line in "[-0-9.,\r\n ex]{0,140}", n in 1usize..=10) {
            let text = line.split('\n').next().unwrap_or("");
            let text = text.strip_suffix('\r').unwrap_or(text);
            let fields: Vec<&str> = text.split(',').collect();
            let plain = |f: &str| {
                let d = f.strip_prefix('-').unwrap_or(f);
                let digits = d.bytes().filter(u8::is_ascii_digit).count();
                d.bytes().all(|c| c.is_ascii_digit() || c == b'.') && d.bytes().filter(|&c| c == b'.').count() <= 1 && (1..=MAX_DIGITS).contains(&digits)
            };
            let want = (line.contains('\n') && fields.len() == n && fields.iter().all(|f| plain(f))).then(|| fields.iter().map(|f| fast_float2::parse::<f64, _>(f.as_bytes()).unwrap().to_bits()).collect::<Vec<_>>());
            let got = both(line.as_bytes(), n).map(|(_, v)| v[..n].iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            prop_assert_eq!(got, want, "{:?}", line);
        }

        /// Well-formed lines of 7 to 10 fields, long and short, with the rest of a buffer after:
        /// accepted unless a field has no digit or too many, with fast-float's values.
        #[test]
        fn sample_lines_agree(fields in proptest::collection::vec((any::<bool>(), "[0-9]{0,10}", proptest::option::of("[0-9]{0,10}")), 7..=10), crlf in any::<bool>(), tail in "[-0-9.,\n]{0,20}") {
            let n = fields.len();
            let mut line = fields.iter().map(|(neg, i, f)| format!("{}{}{}", if *neg { "-" } else { "" }, i, f.as_ref().map(|f| format!(".{f}")).unwrap_or_default())).collect::<Vec<_>>().join(",");
            line.push_str(if crlf { "\r\n" } else { "\n" });
            let len = line.len();
            line.push_str(&tail);
            let texts: Vec<&str> = line[..len].trim_end().split(',').collect();
            let digits = |f: &str| f.bytes().filter(u8::is_ascii_digit).count();
            let exact = texts.iter().all(|f| (1..=MAX_DIGITS).contains(&digits(f)));
            match both(line.as_bytes(), n) {
                Some((consumed, v)) => {
                    prop_assert!(exact);
                    prop_assert_eq!(consumed, len);
                    for (f, x) in texts.iter().zip(v) {
                        prop_assert_eq!(x.to_bits(), fast_float2::parse::<f64, _>(f.as_bytes()).unwrap().to_bits(), "{}", f);
                    }
                }
                None => prop_assert!(!exact, "{:?} refused", line),
            }
        }
    }

    #[test]
    fn signs_zero_and_shapes() {
        assert_eq!(one("-0.000").map(f64::to_bits), Some((-0.0f64).to_bits()));
        assert_eq!(one("5."), Some(5.0));
        assert_eq!(one(".25"), Some(0.25));
        assert_eq!(one("123456789.123456"), Some(123456789.123456));
        for refused in [
            "",
            "-",
            ".",
            "-.",
            "1e3",
            "+1",
            " 1",
            "inf",
            "nan",
            "1.2.3",
            "1-2",
            "1234567890123456",
        ] {
            assert_eq!(one(refused), None, "{refused:?}");
        }
    }

    #[test]
    fn lines_need_exactly_n_fields_and_a_line_end() {
        assert_eq!(both(b"1,2,3\n", 3).map(|r| r.0), Some(6));
        assert_eq!(both(b"1,2,3\n", 3).unwrap().1[..3], [1.0, 2.0, 3.0]);
        assert_eq!(both(b"1,2,-3.5\r\nx", 3).map(|r| r.0), Some(10));
        for refused in [
            &b"1,2,3"[..],
            b"1,2\n",
            b"1,2,3,4\n",
            b"1,2,3\r",
            b"1,,3\n",
            b"1,2 ,3\n",
            b"1,2,3 \n",
            b"1,2,3\r\r\n",
        ] {
            assert_eq!(both(refused, 3), None, "{:?}", String::from_utf8_lossy(refused));
        }
    }
}
