"""Each optimiser finds the minimum of a known noisy quadratic (the truth is analytic)."""

import numpy as np
import pytest

from hipexo.optimize import make_optimizer
from hipexo.optimize.baselines import grid_space, paper_grid
from hipexo.optimize.space import Space

SPACE = Space.build(["end", "mag"], {"end_pct": (35.0, 69.0), "magnitude_nm_per_kg": (0.0, 0.30)})
X_STAR = np.array([0.62, 0.35])


def f(x):
    return 60.0 * float(np.sum((np.asarray(x) - X_STAR) ** 2)) - 20.0


def drive(name, n, noise_sd, seed=4, **kw):
    rng = np.random.default_rng(seed)
    opt = make_optimizer(name, SPACE, seed, **kw)
    for i in range(n):
        x = opt.ask()
        opt.tell(x, f(x) + rng.normal(0.0, noise_sd), noise_sd, i / n)
    return opt.recommend()


@pytest.mark.parametrize(("name", "n", "tol"), [("cma", 60, 0.12), ("bo", 18, 0.10), ("random", 80, 0.15)])
def test_optimizer_finds_the_minimum_of_a_noisy_quadratic(name, n, tol):
    best = drive(name, n, noise_sd=0.5)
    # a wrong step (ascending, ignoring tell, recommending the last point) lands far away:
    # the cube's corners are 0.5-0.7 from X_STAR
    assert np.linalg.norm(best - X_STAR) < tol, best


def test_cma_best_incumbent_also_finds_it():
    best = drive("cma", 60, noise_sd=0.5, incumbent="best")
    assert np.linalg.norm(best - X_STAR) < 0.12, best


def test_cma_best_incumbent_is_the_lowest_told_estimate():
    opt = make_optimizer("cma", SPACE, 4, incumbent="best")
    xs = [opt.ask() for _ in range(3)]
    for x, y in zip(xs, [2.0, -1.5, 0.5], strict=True):
        opt.tell(x, y, 0.1)
    # the second candidate's estimate is the lowest; the mean (the cube's anchor) is elsewhere
    assert np.allclose(opt.recommend(), xs[1])
    assert not np.allclose(make_optimizer("cma", SPACE, 4).recommend(), xs[1])  # the default: the mean


def test_a_noted_remeasurement_replaces_the_incumbents_estimate():
    opt = make_optimizer("cma", SPACE, 4, incumbent="best")
    xs = [opt.ask() for _ in range(3)]
    for x, y in zip(xs, [2.0, -1.5, 0.5], strict=True):
        opt.tell(x, y, 0.1)
    opt.note(xs[1], 1.0, 0.1, 0.5)  # re-measured later at 1.0: now worse than the third candidate's 0.5
    assert np.allclose(opt.recommend(), xs[2])
    assert opt.es.countiter == 0 and len(opt.y) == 3  # not told: the search state is untouched


def test_bo_without_drift_also_finds_it():
    best = drive("bo", 18, noise_sd=0.5, drift=False)
    assert np.linalg.norm(best - X_STAR) < 0.10


def test_grid_picks_the_best_of_the_papers_ten_conditions():
    space = grid_space(SPACE)
    pts = paper_grid(space)
    assert len(pts) == 10  # 5 end timings x 2 magnitudes, none clipped away
    ends = sorted({round(space.profile(x).end_pct, 6) for x in pts})
    assert ends == [21.0, 28.0, 35.0, 42.0, 49.0]
    opt = make_optimizer("grid", space, 0)
    truth = {}
    for _ in range(10):
        x = opt.ask()
        p = space.profile(x)
        y = (p.end_pct - 40.0) ** 2 / 10.0 + 100.0 * (p.magnitude_nm_per_kg - 0.12) ** 2
        truth[(p.end_pct, p.magnitude_nm_per_kg)] = y
        opt.tell(x, y, 0.0)
    assert opt.done
    best = space.profile(opt.recommend())
    assert (best.end_pct, best.magnitude_nm_per_kg) == min(truth, key=truth.get) == (42.0, 0.12)


def test_cma_generations_are_told_to_pycma():
    opt = make_optimizer("cma", SPACE, 1)
    lam = opt.es.popsize
    for _ in range(2 * lam):
        x = opt.ask()
        opt.tell(x, f(x), 0.0)
    assert opt.es.countiter == 2  # two full generations went into pycma's update


def test_cma_mirrored_sampling_pairs_as_documented():
    """Four parameters: population 8. "all" (the default): four pairs m + sigma y, m - sigma y;
    "pycma": its own count, int(0.5 + 0.16 min(8, 10) + 0.29) = 2 pairs; "none" (the plain
    peer): no two draws opposite. After one generation the default recommends pycma's mean."""
    space = Space.build(["onset", "peak", "end", "mag"])

    def paired(opt):
        d = np.array([opt.ask() for _ in range(8)]) - opt.es.mean
        return sum(any(np.allclose(a, -b, atol=1e-9) for b in d) for a in d)

    for mirrors, lam_mirr in (("all", 4), ("pycma", 2), ("none", 0)):
        opt = make_optimizer("cma", space, 7, mirrors=mirrors)
        assert opt.es.popsize == 8 and opt.es.sp.lam_mirr == lam_mirr
        assert paired(opt) == 2 * lam_mirr
    assert make_optimizer("pycma", space, 7).es.sp.lam_mirr == 0
    opt = make_optimizer("cma", space, 7)
    assert opt.es.sp.lam_mirr == 4
    xs = [opt.ask() for _ in range(8)]
    for x in xs:
        opt.tell(x, float(np.sum((x - 0.6) ** 2)), 0.0)
    assert np.allclose(opt.recommend(), opt.es.result.xfavorite)


def test_cma_starts_at_the_box_centre_or_at_the_papers_profile():
    """"centre": the cube's middle; "paper": the paper's best condition in the unit cube, by
    hand (end (44.6 - 35) / (69 - 35), magnitude 0.11 / 0.30; onset 90 of 70-100, peak 17 of
    5-35), clipped into a box that leaves it out; before any tell the recommendation is the
    start."""
    assert np.allclose(make_optimizer("cma", SPACE, 3).recommend(), [0.5, 0.5])
    assert np.allclose(make_optimizer("cma", SPACE, 3, start="paper").recommend(), [9.6 / 34.0, 0.11 / 0.30])
    four = Space.build(["onset", "peak", "end", "mag"], {"onset_pct": (70.0, 100.0), "peak_pct": (5.0, 35.0),
                                                         "end_pct": (35.0, 69.0), "magnitude_nm_per_kg": (0.0, 0.30)})
    assert np.allclose(make_optimizer("cma", four, 3, start="paper").recommend(),
                       [20.0 / 30.0, 12.0 / 30.0, 9.6 / 34.0, 0.11 / 0.30])
    late = Space.build(["end", "mag"], {"end_pct": (50.0, 69.0), "magnitude_nm_per_kg": (0.0, 0.30)})
    assert np.allclose(make_optimizer("cma", late, 3, start="paper").recommend(), [0.0, 0.11 / 0.30])
    with pytest.raises(ValueError, match="'prior', 'centre' or 'paper'"):
        make_optimizer("cma", SPACE, 3, start="grid")


def test_cma_prior_step_is_the_prior_sd_clipped_and_one_parameter_spaces_work():
    """With a prior each coordinate's first step is its SD in the unit cube, clipped to
    0.02-0.5 (pycma caps any step at a third of the box): SDs 0.3 %, 20 % and 90 % of the
    range give 0.02, 0.2 and 1/3. A single parameter (pycma needs two: a dummy is added and
    ignored) still converges on a noise-free quadratic with its minimum at 0.7."""
    three = Space.build(["onset", "end", "mag"], {"onset_pct": (70.0, 100.0), "end_pct": (35.0, 69.0),
                                                  "magnitude_nm_per_kg": (0.0, 0.30)})
    prior = {"mean": {"onset_pct": 85.0, "end_pct": 47.0, "magnitude_nm_per_kg": 0.18},
             "sd": {"onset_pct": 0.003 * 30.0, "end_pct": 0.2 * 34.0, "magnitude_nm_per_kg": 0.9 * 0.30}}
    assert np.allclose(make_optimizer("cma", three, 1, prior=prior).es.stds, [0.02, 0.2, 1.0 / 3.0], rtol=1e-4)
    one = Space.build(["mag"], {"magnitude_nm_per_kg": (0.0, 0.30)})
    for kw in ({}, {"prior": {"mean": {"magnitude_nm_per_kg": 0.06}, "sd": {"magnitude_nm_per_kg": 0.03}}}):
        opt = make_optimizer("cma", one, 2, **kw)
        for _ in range(80):
            x = opt.ask()
            assert x.shape == (1,) and 0.0 <= x[0] <= 1.0
            opt.tell(x, float((x[0] - 0.7) ** 2), 0.0)
        assert opt.recommend() == pytest.approx([0.7], abs=0.03)


def test_cma_hands_out_only_samples_that_keep_the_stride_order():
    """A narrow box where many of pycma's draws break peak < end: every candidate handed out
    is one of pycma's own draws (resampled, not repaired), and it is feasible."""
    tight = Space.build(["onset", "peak", "end"], {"onset_pct": (85.0, 100.0), "peak_pct": (0.0, 20.0),
                                                   "end_pct": (5.0, 25.0)})
    opt = make_optimizer("cma", tight, 5)
    real_ask, redraws = opt.es.ask, []
    opt.es.ask = lambda *a, **k: (redraws.append(a), real_ask(*a, **k))[1]
    for _ in range(3):
        for i in range(opt.es.popsize):
            x = opt.ask()
            assert tight.feasible(x)
            assert np.allclose(x, opt._batch[i][:3])  # the draw itself
            opt.tell(x, float(np.sum(x)), 0.0)
    assert sum(a == (1,) for a in redraws) >= 3  # the test saw infeasible draws


def test_cma_mirrors_half_of_any_population_and_pycmas_count_below_four():
    """"all" mirrors lambda // 2 pairs for pycma's default population at 1-4 parameters (6,
    6, 7, 8: 3, 3, 3, 4 pairs) and for a population of 4 (2); below 4, pycma's own count."""
    for names, pairs in ((["mag"], 3), (["end", "mag"], 3), (["peak", "end", "mag"], 3),
                         (["onset", "peak", "end", "mag"], 4)):
        opt = make_optimizer("cma", Space.build(names), 1)
        assert opt.es.sp.lam_mirr == pairs == opt.es.popsize // 2
    assert make_optimizer("cma", Space.build(["end", "mag"]), 1, popsize=4).es.sp.lam_mirr == 2
    small = make_optimizer("cma", Space.build(["end", "mag"]), 1, popsize=3)
    assert small.es.sp.lam_mirr == make_optimizer("cma", Space.build(["end", "mag"]), 1, popsize=3,
                                                  mirrors="pycma").es.sp.lam_mirr


def test_cma_trend_ranks_a_generation_at_one_time():
    """With the session's own drift (pooling "trend") pycma is told each value moved to the
    generation's last time: y - beta (t - t_last), beta the shrunk slope of the re-measures."""
    from hipexo.optimize.trend import shrunk_slope

    opt = make_optimizer("cma", SPACE, 3)
    opt.pooling = "trend"
    told = []
    lam = opt.es.popsize
    xs = [opt.ask() for _ in range(lam)]
    ys = [1.0 + 0.1 * i for i in range(lam)]
    opt.tell(xs[0], ys[0], 0.01, 0.0)
    opt.note(xs[0], ys[0] + 0.5 * 20.0, 0.01, 20.0)  # the same point, 20 s later: drift 0.5 /s
    real_tell = opt.es.tell
    opt.es.tell = lambda X, f: (told.append(list(f)), real_tell(X, f))
    for i in range(1, lam):
        opt.tell(xs[i], ys[i], 0.01, 20.0 + i)
    beta = shrunk_slope([m for _, m in opt.measurements().values()])
    assert beta == pytest.approx(0.5, rel=1e-3)
    times = np.array([0.0] + [20.0 + i for i in range(1, lam)])
    assert np.allclose(told[0], np.array(ys) - beta * (times - times.max()))


def test_cma_learns_a_full_covariance_and_is_silent(tmp_path, monkeypatch, capsys):
    """On a valley along x1 = x2 the covariance learns the correlation (a diagonal-only
    CMA-ES would not); pycma prints nothing and writes no outcmaes files."""
    monkeypatch.chdir(tmp_path)
    opt = make_optimizer("cma", SPACE, 2, mirrors="none")
    for _ in range(6 * opt.es.popsize):
        x = opt.ask()
        opt.tell(x, float(100.0 * (x[0] - x[1]) ** 2 + (x[0] + x[1] - 1.0) ** 2), 0.0)
    c = opt.es.C
    assert c[0, 1] / np.sqrt(c[0, 0] * c[1, 1]) > 0.5
    assert capsys.readouterr().out == "" and list(tmp_path.iterdir()) == []
