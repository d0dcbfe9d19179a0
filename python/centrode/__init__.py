"""centrode: planar mechanism analysis and synthesis in nodal coordinates.

The compiled core is ``centrode._centrode`` (Rust, built by maturin). The main entry points:

- :class:`Problem` -- a problem file (``Problem.load(path)`` or ``Problem.from_toml(text)``);
- :class:`Mechanism` -- ``problem.mechanism()`` or ``Mechanism.from_dicts(points, bodies, driver)``,
  with ``analyze(phi_deg, centres=..., accelerations=...)`` returning numpy arrays;
- :class:`SynthesisProblem` -- ``problem.synthesis()``: ``names``, ``bounds``, ``x0``,
  ``objective``, ``gradient``, ``residuals``, ``jacobian``, ``constraints``,
  ``constraint_jacobian`` and ``objectives(Z)`` for a batch evaluated in parallel;
- :func:`synthesize` -- run an optimizer, get a :class:`SynthesisResult`;
- :class:`Campaign` -- a campaign folder (``centrode campaign plan``): its tasks, their
  results, and each task run from Python (a notebook, a process pool, Dask);
- :class:`CentrodeError` -- bad input, with the same message as the command line.
"""

from ._centrode import (
    CentrodeError,
    Mechanism,
    Problem,
    SynthesisProblem,
    SynthesisResult,
    __version__,
)

from .campaign import Campaign

__all__ = [
    "Campaign",
    "CentrodeError",
    "Mechanism",
    "Problem",
    "SynthesisProblem",
    "SynthesisResult",
    "synthesize",
    "__version__",
]


def synthesize(
    problem, optimizer="auto", seed=None, budget=None, seconds=None, threads=None, callback=None
):
    """Optimizes a synthesis problem's design.

    ``problem`` is a :class:`SynthesisProblem` or a :class:`Problem` with a ``[synthesis]``
    section. ``optimizer`` names a method as the command line's ``--optimizer`` does
    (``"auto"``, ``"lbfgs"``, ``"lm"``, ``"sqp"``, ``"nelder-mead"``, ``"de"``, ``"pso"``,
    ``"cmaes"`` or ``"de+lbfgs"`` and the like); ``budget`` bounds the objective evaluations
    (default 75 000 for ``auto``, 20 000 for the others), ``seconds`` the wall-clock time.
    ``seed`` is an integer, a ``numpy.random.Generator`` (the seed is drawn from it) or None
    (drawn from fresh entropy); the result's ``seed`` is the one used. ``threads``: a count,
    or 0, -1 or None for one per core. Ctrl-C stops the run (``KeyboardInterrupt``). The result
    has scipy's ``x``, ``fun``, ``nfev``, ``njev``, ``success`` and ``message``.
    ``callback(nfev, fun)`` is called with the progress (evaluations, best objective) every
    20 ms or so while it changes; raising ``StopIteration`` in it ends the run with its result
    (scipy's convention), any other exception stops the run and is raised.
    """
    if isinstance(problem, Problem):
        problem = problem.synthesis()
    return problem.synthesize(optimizer, seed, budget, seconds, threads, callback)
