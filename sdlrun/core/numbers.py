"""How sdlrun writes numbers, everywhere (console, report, LaTeX, MLflow tags): to the digits that
mean something. Pure Python.

* a single value: three significant digits (``fmt``; large values without a fraction);
* mean ± std: the std to two significant digits and the mean to the same decimal place, as the GUM
  recommends (``11.9684 ± 0.00065``, ``1.1003 ± 0.0077``, ``36 ± 12``); a zero std is written ``± 0``;
* a figure beside a mean ± std (a p95): at the mean's decimal place (``fmt_like``);
* a share of trials with its interval: ``66.7 % (2/3; Wilson 95 %: 20.8–93.9 %)`` (``fmt_share``);
* n/a for a missing or non-finite value.
"""

from __future__ import annotations

import math

__all__ = ["fmt", "fmt_like", "fmt_pm", "fmt_share"]


def fmt(v: float | None, digits: int = 3) -> str:
    if v is None or not math.isfinite(v):
        return "n/a"
    return f"{v:.{digits}g}" if abs(v) < 10 ** digits else f"{v:.0f}"


def _decimals_for(std: float, sig: int = 2) -> int:
    """Decimal places that show ``std`` to ``sig`` significant digits (negative: round to tens...)."""
    return sig - 1 - int(math.floor(math.log10(abs(std))))


def fmt_pm(mean: float, std: float | None) -> str:
    """``mean ± std`` with the std's precision (module docstring); the mean alone when std is n/a."""
    if mean is None or not math.isfinite(mean):
        return "n/a"
    if std is None or not math.isfinite(std):
        return fmt(mean)
    if std <= 1e-12 * max(1.0, abs(mean)):
        return f"{fmt(mean)} ± 0"
    d = _decimals_for(std)
    if d > 0:
        return f"{mean:.{d}f} ± {std:.{d}f}"
    step = 10 ** (-d)
    return f"{round(mean / step) * step:.0f} ± {round(std / step) * step:.0f}"


def fmt_like(v: float | None, mean: float | None, std: float | None) -> str:
    """``v`` at the decimal place :func:`fmt_pm` gives ``mean`` (a p95 beside ``mean ± std``);
    :func:`fmt` when the std is n/a or zero."""
    if v is None or not math.isfinite(v):
        return "n/a"
    if std is None or not math.isfinite(std) or mean is None or not math.isfinite(mean) or \
            std <= 1e-12 * max(1.0, abs(mean)):
        return fmt(v)
    d = _decimals_for(std)
    if d > 0:
        return f"{v:.{d}f}"
    step = 10 ** (-d)
    return f"{round(v / step) * step:.0f}"


def fmt_share(k: int, n: int, lo: float, hi: float) -> str:
    """``100·k/n %`` with k/n and the Wilson 95 % interval (lo, hi as fractions), each at three
    significant digits: the console's and the report's one spelling."""
    if not n:
        return "n/a (no trials)"
    return f"{fmt(100.0 * k / n)} % ({k}/{n}; Wilson 95 %: {fmt(100.0 * lo)}–{fmt(100.0 * hi)} %)"
