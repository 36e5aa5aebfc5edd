#!/usr/bin/env python3
"""Reference values for rotometer_core::stats' clustered and reliability statistics, computed
with statsmodels (0.15.0 when recorded), pingouin (0.7.0), SciPy (1.17.1) and NumPy.

Not run in CI: the values it prints are pasted as literals into the Rust tests in
core/src/stats/{clustered,random_effects,reliability}.rs, each beside the inputs that produced
them. Re-run after an upgrade to see whether the libraries changed:
    pip install scipy statsmodels pingouin && python3 scripts/stats_reference_clustered.py
"""
import numpy as np
import pandas as pd
import pingouin as pg

pg.options["round.column.CI95"] = None
import statsmodels.api as sm
from scipy import stats
from statsmodels.stats.meta_analysis import combine_effects


def f(v):
    return repr(float(v))


# Bouts (left, right) that the Rust tests rebuild with the same integer arithmetic.
def bouts(k, a, b, c):
    return [((i * a) % c, (i * b + 3) % (c + 2)) for i in range(k)]


def quasi_binomial(case, bl):
    left = np.array([x[0] for x in bl], float)
    right = np.array([x[1] for x in bl], float)
    keep = (left + right) > 0
    left, right = left[keep], right[keep]
    n = left + right
    exog = np.ones((len(right), 1))
    # Shares with the bouts' sizes as variance weights: the textbook Pearson chi2 / (k - 1).
    # (With a two-column endog, statsmodels 0.15's scale='X2' is not divided that way.)
    model = sm.GLM(right / n, exog, family=sm.families.Binomial(), var_weights=n)
    fit = model.fit(scale="X2")
    plain = model.fit(scale=1.0)
    print(f"quasi {case}: phi={f(fit.scale)} p_quasi={f(fit.pvalues[0])} p_wald_phi1={f(plain.pvalues[0])}")


def random_effects(case, counts):
    left = np.array([c[0] for c in counts], float)
    right = np.array([c[1] for c in counts], float)
    y = np.log((right + 0.5) / (left + 0.5))
    v = 1 / (right + 0.5) + 1 / (left + 0.5)
    res = combine_effects(y, v, method_re="dl")
    lo, hi = res.conf_int()[1]
    print(f"re {case}: mean={f(res.mean_effect_re)} se={f(res.sd_eff_w_re)} lo={f(lo)} hi={f(hi)} tau2={f(res.tau2)}")
    # statsmodels weighs with a negative DL tau2 as it is; DerSimonian-Laird truncate it at 0,
    # where the random-effects estimate is the fixed-effect one:
    lo, hi = res.conf_int()[0]
    print(f"fe {case}: mean={f(res.mean_effect_fe)} se={f(res.sd_eff_w_fe)} lo={f(lo)} hi={f(hi)}")


def icc(case, matrix):
    n, k = matrix.shape
    rows = [(i, j, matrix[i, j]) for i in range(n) for j in range(k)]
    df = pd.DataFrame(rows, columns=["t", "r", "y"])
    out = pg.intraclass_corr(data=df, targets="t", raters="r", ratings="y").set_index("Type")
    for t in ["ICC(A,1)", "ICC(C,1)"]:
        row = out.loc[t]
        print(f"icc {case} {t}: icc={f(row['ICC'])} lo={f(row['CI95'][0])} hi={f(row['CI95'][1])} F={f(row['F'])} p={f(row['pval'])}")


def main():
    quasi_binomial("over", [(8, 1), (1, 7), (9, 2), (0, 6), (7, 1), (2, 9), (6, 3), (1, 8), (5, 5), (0, 4)])
    quasi_binomial("over_biased", [(2, 9), (1, 7), (6, 3), (0, 6), (1, 8), (2, 9), (7, 2), (1, 8), (0, 5), (3, 3), (0, 0)])
    quasi_binomial("under", [(3, 4), (4, 4), (3, 5), (4, 3), (5, 4), (4, 5), (3, 4), (4, 4)])
    quasi_binomial("right", bouts(20, 3, 11, 6))

    random_effects("spread", [((i * 7) % 23 + 1, (i * 5) % 29 + 2) for i in range(15)])
    random_effects("homogeneous", [(10 + i % 3, 12 + i % 2) for i in range(10)])

    wine = pg.read_dataset("icc").pivot_table(index="Wine", columns="Judge", values="Scores").to_numpy()
    print("wine matrix:", wine.tolist())
    icc("wine", wine)
    li = np.array([[((i * a) % 11 - 5) / 10 for a in (3, 4, 7)] for i in range(1, 13)])
    print("li matrix:", li.tolist())
    icc("li", li)

    x = np.array([((i * 7) % 13 - 6) / 10 for i in range(20)])
    y = np.array([((i * 7) % 13 - 6) / 10 + ((i * 3) % 5 - 2) / 10 for i in range(20)])
    r = stats.pearsonr(x, y).statistic
    print(f"pearson split: r={f(r)} spearman_brown={f(2 * r / (1 + r))}")

    q = np.array([((i * 37) % 101) / 50 - 1 for i in range(41)])
    print(f"quantiles: q025={f(np.quantile(q, 0.025))} q975={f(np.quantile(q, 0.975))}")


main()
