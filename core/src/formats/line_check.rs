//! The upload check's fast path: runs of lines that [`plain_line`] would accept — found
//! without converting the sensor values.
//!
//! The server checks every uploaded recording in full while it streams in (a malformed file is
//! refused before anything is registered), but the check keeps only the number of samples and
//! the first and last time. Converting nine sensor values per line that nobody reads was ~40 %
//! of the server's CPU during a 24-hour upload (`perf`) on a machine whose two cores
//! the upload fills. Here the buffer is classified 64 bytes at a time (the safe `wide` crate:
//! SSE2 compares and `movemask`; the workspace forbids `unsafe`), the plain-decimal grammar is
//! checked on the resulting bit masks for every line of the block at once, and only each
//! line's timestamp is converted.
//!
//! **Contract** (`tests::accepted_runs_are_plain_lines`): every line of a [`Run`] is one that
//! [`plain_line`] accepts, with the same length and the same timestamp bit for bit, and the
//! timestamps increase. The run stops at the first line it cannot vouch for; the reader then
//! takes that line through its usual paths, so the check accepts and refuses exactly the lines
//! a full read does, with the same messages. Beside everything [`plain_line`] refuses, a run
//! leaves to those paths lines with a field longer than 15 bytes, a `\r\n` split by a block
//! edge, and the last ~600 bytes of the buffer (a timestamp needs a full line window).
//!
//! The grammar on masks (bit `i` = byte `i`), per line: every byte is a digit, `,`, `.`, `-`,
//! or the line end (`\n`, or `\r\n`); there are `n − 1` commas; a `-` only starts a field; no
//! field has two dots (carry trick: adding the digit mask to the dots shifted by one runs each
//! dot's carry through the digits after it, which must not land on another dot); no field is
//! without digits (the same trick from each field start through `-` and `.`: it must not land
//! on a separator); no field has 16 or more bytes (no run of 16 in-field bits). Such a field
//! is an optional `-`, then 1 to 15 digits with at most one `.` among them: exactly a field
//! [`plain_line`] converts. Carries and runs continue from one block to the next.
//!
//! Measured on 300 000 lines of the bench day (`valgrind --tool=cachegrind --cache-sim=no
//! rotometer bench --child check --file F`, against `--child parse`): 137.7 M instructions
//! against the full read's 236.4 M. A first form checked one line at a time (its newline found
//! in up to 128 classified bytes, masks as `u128`): 153.5 M — most bytes were classified
//! twice. Built for `x86-64-v2` (hardware `popcnt`) the check takes 124.5 M; not done, the
//! release is built for the baseline.
//!
//! [`plain_line`]: super::plain_decimal::plain_line

use super::plain_decimal::{LINE_WINDOW, first_field_value};
use wide::u8x16;

/// Bytes per block: one `u64` of mask bits.
const BLOCK: usize = 64;
/// Bytes per SIMD vector.
const LANES: usize = 16;

/// The lines a [`plain_lines_check`] vouched for.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Run {
    /// Bytes of those lines, line ends included.
    pub bytes: usize,
    pub lines: usize,
    /// Timestamps of the first and the last of them (when `lines > 0`).
    pub first_t: f64,
    pub last_t: f64,
}

/// Bit masks of the byte classes of one block.
struct Classes {
    newline: u64,
    cr: u64,
    comma: u64,
    dot: u64,
    minus: u64,
    digit: u64,
}

impl Classes {
    #[inline(always)]
    fn of(block: &[u8; BLOCK]) -> Self {
        let mut c = Classes {
            newline: 0,
            cr: 0,
            comma: 0,
            dot: 0,
            minus: 0,
            digit: 0,
        };
        for k in 0..BLOCK / LANES {
            let mut lanes = [0u8; LANES];
            lanes.copy_from_slice(&block[k * LANES..(k + 1) * LANES]);
            let x = u8x16::new(lanes);
            let bits = |v: u8x16| u64::from(v.to_bitmask()) << (k * LANES);
            let eq = |b: u8| bits(x.simd_eq(u8x16::splat(b)));
            c.newline |= eq(b'\n');
            c.cr |= eq(b'\r');
            c.comma |= eq(b',');
            c.dot |= eq(b'.');
            c.minus |= eq(b'-');
            // A digit is a byte whose distance above '0' (wrapping) is at most 9.
            let above_zero = x - u8x16::splat(b'0');
            c.digit |= bits(above_zero.min(u8x16::splat(9)).simd_eq(above_zero));
        }
        c
    }
}

/// What the grammar needs from the previous block.
struct Carry {
    /// The previous block's last byte ended a field (or this is the first block): bit 0 starts one.
    field_start: u64,
    /// The previous block's last byte was a dot (the second-dot sum's bit 0).
    dot_top: u64,
    /// Carries out of the two sums.
    dot_sum: u64,
    start_sum: u64,
    /// The previous block's in-field mask, for runs of 16 across the edge.
    in_field: u64,
}

/// The positions, in one block, of bytes that break the grammar (each inside the line it
/// breaks); the line checks come from these and the commas.
#[inline(always)]
fn grammar_breaks(c: &Classes, carry: &mut Carry) -> u64 {
    let sep = c.comma | c.cr | c.newline;
    let other = !(c.digit | c.comma | c.dot | c.minus | c.cr | c.newline);
    // `\r` only right before `\n` (one at the block's last byte is left to the slow path).
    let cr_bad = c.cr & !(c.newline >> 1);
    // A field starts after `,` or `\n` (not after the `\r` of a `\r\n`).
    let starts_after = c.comma | c.newline;
    let starts = (starts_after << 1) | carry.field_start;
    let minus_bad = c.minus & !starts;
    // Second dot: each dot's carry runs through the digits after it.
    let (s, c1) = ((c.dot << 1) | carry.dot_top).overflowing_add(c.digit);
    let (s, c2) = s.overflowing_add(carry.dot_sum);
    let dot_bad = s & !c.digit & c.dot;
    // Field without digits: each start's carry runs through `-` and `.`.
    let sign_or_dot = c.dot | c.minus;
    let (t, c3) = starts.overflowing_add(sign_or_dot);
    let (t, c4) = t.overflowing_add(carry.start_sum);
    let digitless_bad = t & !sign_or_dot & sep;
    // A run of 16 in-field bytes, marked at its last byte (so inside this block when it
    // reaches into it).
    let in_field = !sep;
    let both = (u128::from(in_field) << BLOCK) | u128::from(carry.in_field);
    let r2 = both & (both << 1);
    let r4 = r2 & (r2 << 2);
    let r8 = r4 & (r4 << 4);
    let r16 = r8 & (r8 << 8);
    let long_bad = (r16 >> BLOCK) as u64;
    *carry = Carry {
        field_start: starts_after >> 63,
        dot_top: c.dot >> 63,
        dot_sum: u64::from(c1 | c2),
        start_sum: u64::from(c3 | c4),
        in_field,
    };
    other | cr_bad | minus_bad | dot_bad | digitless_bad | long_bad
}

/// Bits at and above `i` (`i ≤ 64`).
#[inline(always)]
fn from_bit(i: u32) -> u64 {
    if i >= 64 { 0 } else { !0u64 << i }
}

/// The run of lines at the start of `b`, of `n` fields each (1..=10), that [`plain_line`]
/// accepts, with timestamps increasing from `prev_t` — at most `max_lines` of them. Stops at
/// the first line it cannot vouch for (see the module documentation).
///
/// [`plain_line`]: super::plain_decimal::plain_line
pub(crate) fn plain_lines_check(b: &[u8], n: usize, mut prev_t: Option<f64>, max_lines: usize) -> Run {
    let mut run = Run::default();
    if !(1..=10).contains(&n) || max_lines == 0 {
        return run;
    }
    let want_commas = (n - 1) as u32;
    let mut carry = Carry {
        field_start: 1,
        dot_top: 0,
        dot_sum: 0,
        start_sum: 0,
        in_field: 0,
    };
    // The line being checked starts at `run.bytes`; its commas in earlier blocks (a bad byte
    // there has already ended the run).
    let mut earlier_commas = 0u32;
    let mut at = 0usize;
    // Every line start checked has a line window after it (for its timestamp).
    while b.len() >= at + LINE_WINDOW + BLOCK {
        let Some(block) = b[at..].first_chunk::<BLOCK>() else {
            break;
        };
        let c = Classes::of(block);
        let bad = grammar_breaks(&c, &mut carry);
        let mut newlines = c.newline;
        let mut from = from_bit(run.bytes.saturating_sub(at) as u32);
        while newlines != 0 {
            let j = newlines.trailing_zeros();
            newlines &= newlines - 1;
            let line = from & !from_bit(j + 1);
            let commas = earlier_commas + (c.comma & line).count_ones();
            if bad & line != 0 || commas != want_commas {
                return run;
            }
            // Always there: the line starts at most a block before `at + BLOCK`.
            let window = b.get(run.bytes..).and_then(|r| r.first_chunk::<LINE_WINDOW>());
            let Some(t) = window.and_then(first_field_value) else {
                return run;
            };
            if prev_t.is_some_and(|p| t <= p) {
                return run;
            }
            prev_t = Some(t);
            if run.lines == 0 {
                run.first_t = t;
            }
            run.last_t = t;
            run.lines += 1;
            run.bytes = at + j as usize + 1;
            if run.lines == max_lines {
                return run;
            }
            earlier_commas = 0;
            from = from_bit(j + 1);
        }
        earlier_commas += (c.comma & from).count_ones();
        at += BLOCK;
        if bad & from != 0 || earlier_commas > want_commas {
            return run;
        }
    }
    run
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::plain_decimal::plain_line;
    use proptest::prelude::*;

    /// Runs the check on `text` followed by 600 bytes of `x` (room for the line windows), and
    /// replays the run with `plain_line` line by line: the contract.
    fn check(text: &[u8], n: usize) -> Run {
        let mut b = text.to_vec();
        b.extend(std::iter::repeat_n(b'x', 600));
        let run = plain_lines_check(&b, n, None, usize::MAX);
        let (mut at, mut prev) = (0usize, None::<f64>);
        for k in 0..run.lines {
            let mut v = [0.0; 10];
            let len = plain_line(&b[at..], n, &mut v);
            assert!(
                len.is_some(),
                "line {k} accepted, but plain_line refuses it: {:?}",
                String::from_utf8_lossy(text)
            );
            assert!(prev.is_none_or(|p| v[0] > p), "line {k}: time does not increase");
            if k == 0 {
                assert_eq!(run.first_t.to_bits(), v[0].to_bits());
            }
            if k + 1 == run.lines {
                assert_eq!(run.last_t.to_bits(), v[0].to_bits());
            }
            prev = Some(v[0]);
            at += len.unwrap_or(0);
        }
        assert_eq!(run.bytes, at);
        run
    }

    /// A sample-like line: time `t` with three decimals, then fields from the generator.
    fn line(t: usize, fields: &[(bool, String, Option<String>)], crlf: bool) -> String {
        let mut s = format!("{}.{:03}", t / 1000, t % 1000);
        for (neg, i, f) in fields {
            s.push(',');
            if *neg {
                s.push('-');
            }
            s.push_str(i);
            if let Some(f) = f {
                s.push('.');
                s.push_str(f);
            }
        }
        s.push_str(if crlf { "\r\n" } else { "\n" });
        s
    }

    fn field() -> impl Strategy<Value = (bool, String, Option<String>)> {
        (any::<bool>(), "[0-9]{0,7}", proptest::option::of("[0-9]{0,7}"))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(5_000))]

        /// Random text from the CSV alphabet (every grammar mistake in reach): every line a run
        /// accepts, `plain_line` accepts with the same length and time.
        #[test]
        fn accepted_runs_are_plain_lines(text in "[-0-9.,\r\n ex]{0,400}", n in 1usize..=10) {
            check(text.as_bytes(), n);
        }

        /// Runs of near-valid lines (digits with a few signs, dots and commas).
        #[test]
        fn near_valid_runs_are_plain_lines(text in "(([0-9]{1,4}[-.,]?){1,12}\r?\n){1,12}", n in 1usize..=10) {
            check(text.as_bytes(), n);
        }

        /// Sample lines of n fields, each field at most 15 bytes, increasing times, one of them
        /// possibly broken: the run accepts exactly the lines before the first line
        /// `plain_line` refuses (or whose time does not increase), unless a `\r\n` straddles a
        /// block edge.
        #[test]
        fn sample_runs_stop_at_the_first_bad_line(
            rows in proptest::collection::vec((proptest::collection::vec(field(), 9), 1usize..50), 1..40),
            n in 7usize..=10, crlf in any::<bool>(), broken in proptest::option::of((0usize..40, "[-0-9.,\r\n ex]{0,6}", 0usize..100)),
        ) {
            let mut t = 0;
            let mut lines: Vec<String> = rows.iter().map(|(f, dt)| { t += dt; line(t, &f[..n - 1], crlf) }).collect();
            if let Some((k, junk, pos)) = &broken && *k < lines.len() {
                let l = &mut lines[*k];
                let p = pos % (l.len() + 1);
                l.insert_str(p, junk);
            }
            let text = lines.concat();
            let run = check(text.as_bytes(), n);
            // The first line a full read would not take on the fast path.
            let mut b = text.clone().into_bytes();
            b.extend(std::iter::repeat_n(b'x', 600));
            let (mut at, mut prev, mut good) = (0, None::<f64>, 0);
            let mut v = [0.0; 10];
            while let Some(len) = plain_line(&b[at..], n, &mut v) {
                if prev.is_some_and(|p| v[0] <= p) {
                    break;
                }
                prev = Some(v[0]);
                at += len;
                good += 1;
            }
            let all_short = lines.iter().all(|l| l.split([',', '\r', '\n']).all(|f| f.len() <= 15));
            let straddles = text.as_bytes().windows(2).enumerate().any(|(i, w)| w == b"\r\n" && i % BLOCK == BLOCK - 1);
            if all_short && !straddles {
                prop_assert_eq!(run.lines, good, "{:?}", text);
            } else {
                prop_assert!(run.lines <= good);
            }
        }
    }

    #[test]
    fn typical_lines_are_accepted() {
        let day = "0.160,1.0335,-0.0195,0.0468,2.317,-0.488,-0.061,-36.20,-24.70,-18.90\n\
                   0.180,1.0335,-0.0195,0.0468,2.317,-0.488,-0.061,-36.20,-24.70,-18.90\n";
        let run = check(day.as_bytes(), 10);
        assert_eq!(
            (run.lines, run.bytes, run.first_t, run.last_t),
            (2, day.len(), 0.16, 0.18)
        );
        let odd = "12.5,-.5,5.,0,1,2,3\r\n13,1,1,1,1,1,1\n";
        assert_eq!(check(odd.as_bytes(), 7).lines, 2);
        // Fields of 15 bytes, lines of 128: fine.
        let long = format!(
            "1{}\n2{}\n",
            [",123456789.12345"; 7].concat(),
            [",-12345678.12345"; 7].concat()
        );
        assert_eq!(check(long.as_bytes(), 8).lines, 2);
        // As many as asked for, and none after a time that repeats.
        let mut b = day.as_bytes().to_vec();
        b.extend([b'x'; 600]);
        assert_eq!(plain_lines_check(&b, 10, None, 1).lines, 1);
        assert_eq!(plain_lines_check(&b, 10, Some(0.16), 9).lines, 0);
        // Too close to the end of the buffer for a line window.
        assert_eq!(plain_lines_check(day.as_bytes(), 10, None, 9).lines, 0);
    }

    #[test]
    fn grammar_mistakes_stop_the_run() {
        for (bad, n) in [
            (&b"1,2"[..], 3),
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
            (b"1,-123456789.12345,3\n", 3),
            (b"\n", 1),
            (b"\r\n", 1),
        ] {
            // The bad line after k + 1 good ones, at every offset in a block.
            let mut offsets = [false; BLOCK];
            for digits in 1..=13 {
                for k in 0..40 {
                    let rest = ",1".repeat(n - 1);
                    // Times 0, 0.001, 0.002, …: below the bad line's (1), so only its grammar
                    // can stop the run there.
                    let mut text = format!("0.{}{rest}\n", "0".repeat(digits));
                    for i in 1..=k {
                        text.push_str(&format!("0.{i:03}{rest}\n"));
                    }
                    offsets[text.len() % BLOCK] = true;
                    let mut text = text.into_bytes();
                    text.extend_from_slice(bad);
                    let run = check(&text, n);
                    assert_eq!(run.lines, k + 1, "{:?}", String::from_utf8_lossy(&text));
                }
            }
            assert!(offsets.iter().all(|&o| o), "{:?}", String::from_utf8_lossy(bad));
        }
    }
}
