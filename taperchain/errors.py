"""Errors a user can fix: each carries the offending key and prints as one line."""
import math

#: A value echoed in an error is cut to this many characters (a 100 000-character string stays one short line).
SHOWN_CHARACTERS = 60


def shown(value) -> str:
    """``repr(value)`` for an error message, cut to :data:`SHOWN_CHARACTERS` with its full length said."""
    text = repr(value)
    if len(text) <= SHOWN_CHARACTERS:
        return text
    return f"{text[:SHOWN_CHARACTERS]}… ({len(text):,} characters)"


def shown_down(x: float, digits: int = 3) -> str:
    """``x`` to ``digits`` significant digits, rounded down, for a message that sets it against a bound above it.

    ``f"{x:.3g}"`` rounds to nearest: 4.997 elements across a contact that needs ≥ 5 would print as
    "puts 5 elements …; needs ≥ 5", and a largest allowed size 0.019127 mm could print as one the user's
    0.01913 mm is within. Rounded down, a count below its bound prints below it (4.99), and a size
    within the printed limit is within the true one."""
    text = f"{x:.{digits}g}"
    if not (math.isfinite(x) and x > 0.0) or float(text) <= x:
        return text
    unit = 10.0 ** (math.floor(math.log10(x)) - digits + 1)  # one in the last shown digit
    return f"{math.floor(x / unit) * unit:.{digits}g}"


class SceneError(ValueError):
    """Bad input: ``key`` names the scene key (``section.key``) at fault."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(f"{key}: {message}" if key else message)


class UnavailableError(RuntimeError):
    """A requested capability cannot run on this machine (e.g. no MP4 encoder for a movie)."""


class InstabilityError(RuntimeError):
    """A run went numerically wrong (NaN, energy growth, a step that no longer resolves a contact).

    Detected while it runs and reported instead of numbers: ``t_us`` is when it was seen, ``where``
    the grain or contact, ``what`` what went wrong, ``hint`` what to change. ``run``, where the
    solver can give it, is the run up to the stop (its series and the observables found before),
    which ``taperchain run --out`` still writes.
    """

    kind = "numerically unstable"

    def __init__(self, what: str, *, t_us: float, where: str, hint: str = "", run=None):
        self.what, self.t_us, self.where, self.hint, self.run = what, t_us, where, hint, run
        super().__init__(f"{self.kind} at t = {t_us:.6g} µs, {where}: {what}" + (f"; {hint}" if hint else ""))


class BreakdownError(InstabilityError):
    """The model stopped meaning anything (grains passed through each other); reported like an instability."""

    kind = "the model breaks down"
