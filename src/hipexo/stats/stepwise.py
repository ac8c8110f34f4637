"""Backward elimination of fixed-effect terms by likelihood-ratio tests (paper §2.5).

Start from the full model (``y ~ Mag:Tim2 + Mag:Tim + Mag + 1``). At each step every term of
the current model is tested by dropping it: both models are fitted by maximum likelihood
(REML likelihoods of models with different fixed effects are not comparable) and
LR = 2 (l_full - l_reduced) is referred to chi^2 with 1 df. The term with the largest p is
removed while that p exceeds alpha (0.05). The intercept is a candidate like any other term
*(choice)*: the paper's metabolic model keeps only ``Mag:Tim``, so its intercept was removed.
At least one term always remains. The final model is refitted by REML and reported with
t-tests (see `hipexo.stats.mixed`).

Hierarchy *(choice, default)*: the terms form a polynomial in timing scaled by magnitude, and
a lower power of timing is not a candidate while a higher one is in the model (``Mag:Tim`` is
protected by ``Mag:Tim2``; the marginality principle, Nelder 1977, Peixoto 1987). Without it,
Mag x Tim and Mag x Tim^2 (correlation 0.99 over 21-49 %) split one effect between them and
which one survives is a coin toss of the noise. ``hierarchy={}`` gives the plain elimination
(the paper's preload model, Mag x Tim^2 without Mag x Tim, needs it).
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd
from scipy import stats

from hipexo.stats.mixed import FULL_TERMS, MixedFit, fit_mixed

ALPHA = 0.05  # significance threshold [paper §2.5]
#: term -> the higher-order term that keeps it in the model while present
TIMING_HIERARCHY: dict[str, str] = {"Mag:Tim": "Mag:Tim2"}


@dataclass(frozen=True)
class EliminationStep:
    """One candidate test: dropping `term` from the model `from_terms`."""

    step: int
    from_terms: tuple[str, ...]
    term: str
    lr_statistic: float
    p_value: float
    dropped: bool


@dataclass(frozen=True)
class StepwiseResult:
    final: MixedFit
    steps: list[EliminationStep]
    dropped: list[str]

    def as_dict(self) -> dict:
        out = self.final.as_dict()
        out["dropped"] = list(self.dropped)
        out["elimination"] = [
            {
                "step": s.step,
                "from_terms": list(s.from_terms),
                "term": s.term,
                "lr_statistic": s.lr_statistic,
                "lr_p_value": s.p_value,
                "dropped": s.dropped,
            }
            for s in self.steps
        ]
        return out


def lr_test(full: MixedFit, reduced: MixedFit) -> tuple[float, float]:
    """Likelihood-ratio statistic and chi^2 p for two nested ML fits."""
    if full.reml or reduced.reml:
        raise ValueError("likelihood-ratio tests need ML fits (reml=False)")
    k = len(full.terms) - len(reduced.terms)
    lr = max(0.0, 2.0 * (full.loglik - reduced.loglik))
    return lr, float(stats.chi2.sf(lr, k))


def backward_eliminate(
    data: pd.DataFrame,
    terms: tuple[str, ...] | list[str] = FULL_TERMS,
    *,
    response: str = "y",
    group: str = "participant",
    alpha: float = ALPHA,
    hierarchy: dict[str, str] | None = None,
) -> StepwiseResult:
    """Drop the least significant term while its LR p > `alpha`; REML refit of the rest.

    `hierarchy` maps a term to the term that protects it (default `TIMING_HIERARCHY`).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> d = pd.DataFrame({"participant": np.repeat(np.arange(10), 6),
    ...                   "A": np.tile(np.arange(6.0), 10), "B": rng.normal(size=60)})
    >>> d["y"] = 3.0 * d["A"] + np.repeat(rng.normal(0, 1, 10), 6) + rng.normal(0, 0.5, 60)
    >>> backward_eliminate(d, ("A", "B", "(Intercept)")).final.terms
    ('A',)
    """
    protect = TIMING_HIERARCHY if hierarchy is None else hierarchy
    fits: dict[tuple[tuple[str, ...], bool], MixedFit] = {}

    def fit(model_terms: tuple[str, ...], reml: bool) -> MixedFit:
        # A step's reduced fit is the next step's full fit (same data, terms and criterion,
        # and fit_mixed is deterministic): fitted once, the very same numbers.
        key = (model_terms, reml)
        if key not in fits:
            fits[key] = fit_mixed(data, model_terms, response=response, group=group, reml=reml)
        return fits[key]

    current = tuple(terms)
    steps: list[EliminationStep] = []
    dropped: list[str] = []
    step = 0
    while len(current) > 1:
        step += 1
        full = fit(current, False)
        tests = []
        candidates = [t for t in current if protect.get(t) not in current]
        for term in candidates:
            reduced_terms = tuple(t for t in current if t != term)
            reduced = fit(reduced_terms, False)
            lr, p = lr_test(full, reduced)
            tests.append((term, lr, p))
        worst = max(tests, key=lambda item: item[2])
        drop = worst[2] > alpha
        for term, lr, p in tests:
            steps.append(EliminationStep(step, current, term, lr, p, drop and term == worst[0]))
        if not drop:
            break
        dropped.append(worst[0])
        current = tuple(t for t in current if t != worst[0])
    final = fit(current, True)
    return StepwiseResult(final=final, steps=steps, dropped=dropped)
