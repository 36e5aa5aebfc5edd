#!/usr/bin/env python3
"""Reference values for rotometer_core::stats, computed with SciPy (1.17.1 when recorded).

Not run in CI: the values it prints are pasted as literals into the Rust tests in
core/src/stats/*.rs, each beside the call that produced it. Re-run after a SciPy upgrade to see
whether SciPy's behaviour changed:  pip install scipy && python3 scripts/stats_reference.py
"""
import numpy as np
import scipy
from scipy import stats

# Deterministic samples that the Rust tests rebuild with the same integer arithmetic
# (IEEE division of small integers gives the same f64 in both languages).


def signed_hundredths(n):
    """Distinct |x|: (i+1)/100 with a sign pattern; no ties, no zeros."""
    return [(i + 1) / 100 * (-1 if (i * i + 3 * i) % 7 < 3 else 1) for i in range(n)]


def li_like(n, a, b):
    """Laterality indices from left/right counts: many ties, some zeros."""
    out = []
    for i in range(n):
        left = (i * a) % 17 + 1
        right = (i * b) % 19 + 1
        out.append((right - left) / (right + left))
    return out


def f(v):
    return repr(float(v))


def wilcoxon_cases():
    cases = {
        "n1": [0.5],
        "n5_exact": [0.1, -0.2, 0.3, 0.4, 0.5],
        "n10_all_positive": [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5],
        "n8_ties": [0.2, -0.2, 0.5, 0.5, -0.1, 0.3, 0.3, 0.7],
        "n10_zeros": [0.0, 0.0, 0.1, -0.3, 0.4, 0.2, 0.5, 0.6, -0.05, 0.25],
        "n13_ties": [0.1, 0.1, -0.2, 0.3, 0.3, 0.3, -0.4, 0.5, 0.6, 0.7, 0.8, -0.9, 1.0],
        "n14_ties": [0.1, 0.1, -0.2, 0.3, 0.3, 0.3, -0.4, 0.5, 0.6, 0.7, 0.8, -0.9, 1.0, 0.2],
        "n7_all_equal": [0.3] * 7,
        "n20_all_equal": [0.3] * 20,
        "n5_all_zero": [0.0] * 5,
        "n30_exact": signed_hundredths(30),
        "n50_exact": signed_hundredths(50),
        "n51_asymptotic": signed_hundredths(51),
        "li60": li_like(60, 13, 7),
    }
    for name, x in cases.items():
        r = stats.wilcoxon(x)
        print(f"wilcoxon {name}: stats.wilcoxon(x) -> statistic={f(r.statistic)} pvalue={f(r.pvalue)}")
    r = stats.wilcoxon([0.0] * 20)
    print(f"wilcoxon n20_all_zero: stats.wilcoxon([0.0]*20) -> pvalue={f(r.pvalue)} (NaN in SciPy)")


def mann_whitney_cases():
    cases = {
        "1v1": ([0.2], [0.4]),
        "1v1_equal": ([0.2], [0.2]),
        "5v4_scipy_doc": ([19, 22, 16, 29, 24], [20, 11, 17, 12]),
        "3v8_separated": ([0.5, 0.6, 0.7], [-0.1, -0.2, -0.3, -0.4, 0.0, 0.1, 0.2, 0.3]),
        "8v8_exact": (signed_hundredths(16)[:8], signed_hundredths(16)[8:]),
        "8v100_exact": (signed_hundredths(108)[::13][:8],
                        [v for i, v in enumerate(signed_hundredths(108)) if i % 13 != 0 or i >= 104]),
        "9v9_asymptotic": (signed_hundredths(18)[:9], signed_hundredths(18)[9:]),
        "6v5_ties": ([0.1, 0.2, 0.2, 0.4, 0.5, 0.5], [0.0, 0.2, -0.1, 0.3, 0.1]),
        "20v25_li": (li_like(20, 13, 7), li_like(25, 5, 11)),
        "10v10_all_equal": ([0.25] * 10, [0.25] * 10),
    }
    for name, (x, y) in cases.items():
        r = stats.mannwhitneyu(x, y)
        print(f"mwu {name} (n={len(x)},{len(y)}): stats.mannwhitneyu(x, y) -> "
              f"statistic={f(r.statistic)} pvalue={f(r.pvalue)}")


def descriptive_cases():
    cases = {
        "n2": [0.1, 0.3],
        "n5": [0.1, -0.2, 0.3, 0.4, 0.5],
        "n6": [0.3, -0.1, 0.2, 0.25, -0.4, 0.6],
        "n7": [0.3, -0.1, 0.2, 0.25, -0.4, 0.6, 0.0],
        "n10_ties": [0.2, -0.2, 0.5, 0.5, -0.1, 0.3, 0.3, 0.7, 0.0, 0.0],
        "n30": signed_hundredths(30),
        "li60": li_like(60, 13, 7),
        "n100": li_like(100, 5, 11),
    }
    for name, x in cases.items():
        x = np.asarray(x)
        ci = stats.ttest_1samp(x, 0).confidence_interval(0.95)
        mci = stats.quantile_test(x, p=0.5).confidence_interval(0.95)
        print(f"describe {name}: mean={f(np.mean(x))} median={f(np.median(x))} "
              f"sd={f(np.std(x, ddof=1))} share_neg={f(np.mean(x < 0))} "
              f"mean_ci=({f(ci.low)}, {f(ci.high)}) median_ci=({f(mci.low)}, {f(mci.high)})")


def cohort_case():
    # Participants' pooled (left, right) at 90° for the cohort test in laterality.rs.
    a = [(30, 20), (25, 25), (40, 22), (12, 10), (18, 30), (50, 35), (9, 4), (22, 21)]
    b = [(20, 30), (15, 25), (33, 31), (10, 18), (27, 26), (11, 19), (8, 16)]
    li_a = [(r - l) / (r + l) for l, r in a]
    li_b = [(r - l) / (r + l) for l, r in b]
    for name, li in (("A", li_a), ("B", li_b)):
        x = np.asarray(li)
        ci = stats.ttest_1samp(x, 0).confidence_interval(0.95)
        mci = stats.quantile_test(x, p=0.5).confidence_interval(0.95)
        w = stats.wilcoxon(x)
        print(f"cohort {name}: mean={f(x.mean())} ci=({f(ci.low)}, {f(ci.high)}) "
              f"median={f(np.median(x))} median_ci=({f(mci.low)}, {f(mci.high)}) "
              f"share_left={f(np.mean(x < 0))} wilcoxon stat={f(w.statistic)} p={f(w.pvalue)}")
    m = stats.mannwhitneyu(li_a, li_b)
    print(f"compare A vs B: U={f(m.statistic)} p={f(m.pvalue)}")
    for l, r in a[:3]:
        print(f"binomtest({r}, {l + r}) = {f(stats.binomtest(r, l + r).pvalue)}")


if __name__ == "__main__":
    print("scipy", scipy.__version__)
    wilcoxon_cases()
    mann_whitney_cases()
    descriptive_cases()
    cohort_case()
