"""The result types of the IK: one solve (IKResult), many (IKBatchResult), one branch (IKBranch)."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import overload

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import InvalidInputError

_set = object.__setattr__  # the frozen dataclasses refuse their own __setattr__
FLOAT64 = np.dtype(np.float64)
#: The target of a result given none: the origin [m], read-only (shared, as any read-only array it owns).
ORIGIN = np.zeros(3)
ORIGIN.setflags(write=False)


def read_only(value: object, name: str) -> FloatArray:
    """``value`` as a read-only float64 array: kept when it already is one that owns its data, else copied.

    Raises:
        InvalidInputError: When ``value`` is not numeric.
    """
    if type(value) is np.ndarray and value.base is None and value.dtype is FLOAT64 and not value.flags.writeable:
        return value  # nobody can write to it: no copy needed
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be numeric, got {value!r}") from exc
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, init=False)
class IKResult:
    """The outcome of one inverse-kinematics solve.

    Attributes:
        q: Joint configuration [rad, m], shape ``(7,)``; always finite and within the joint limits. On
            failure: for a target outside the workspace, the configuration that reaches the nearest
            reachable point (closed form); otherwise the best configuration found, or the start.
        success: True when the closed-form FK of ``q`` is within the tolerance of the target.
        position_error: Distance from FK(q) to the target [m], computed by robocrane's closed-form FK.
        method: Name of the backend that produced ``q``.
        iterations: Solver iterations (0 for the closed form).
        reason: Empty on success; otherwise a sentence saying why the target was not reached.
        target: The requested boom-tip position [m], shape ``(3,)``.

    The constructor stores read-only float64 arrays of ``q`` and ``target`` (copies, unless given a
    read-only float64 array that owns its data, which nobody can change).

    Raises:
        InvalidInputError: When ``q`` or ``target`` is not numeric.
    """

    q: FloatArray
    success: bool
    position_error: float
    method: str
    iterations: int = 0
    reason: str = ""
    target: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __init__(self, q: object, success: bool, position_error: float, method: str, iterations: int = 0,
                 reason: str = "", target: object = None) -> None:
        # The instance's dict set at once (the frozen dataclass refuses attribute assignment). The solvers call
        # this positionally: a class called with keywords costs about a microsecond more (issue 13).
        q = read_only(q, "IKResult q")
        target = ORIGIN if target is None else read_only(target, "IKResult target")
        _set(self, "__dict__", {"q": q, "success": success, "position_error": position_error, "method": method,
                                "iterations": iterations, "reason": reason, "target": target})

    @classmethod
    def from_read_only(cls, q: FloatArray, success: bool, position_error: float, method: str, iterations: int,
                       reason: str, target: FloatArray) -> IKResult:
        """A result holding ``q`` and ``target`` as given: read-only float64 arrays that own their data.

        For a solver that made both arrays itself and froze them (the closed-form backend): the constructor's
        checks of them (:func:`read_only`) and the class call cost 0.5-0.7 us, about a tenth of a closed-form
        ``Crane.ik`` (issue 13). The caller guarantees what the constructor would check; anything else goes
        through the constructor.
        """
        result = object.__new__(cls)
        fields = result.__dict__  # filled in place: a fifth cheaper than assigning a new dict (measured)
        fields["q"] = q
        fields["success"] = success
        fields["position_error"] = position_error
        fields["method"] = method
        fields["iterations"] = iterations
        fields["reason"] = reason
        fields["target"] = target
        return result

    def __bool__(self) -> bool:
        return self.success


class Reasons(Sequence[str]):
    """The reasons of a batch, one per row (empty where solved): the failures' sentences worded when first read.

    Wording a failure is Python string work of several microseconds, more than the compiled solve of a
    target; a caller that reads only ``success`` and ``position_error`` does not pay for it. Compares equal to
    any sequence of the same strings (a tuple, a list).
    """

    def __init__(self, size: int, word: Callable[[], dict[int, str]] | None = None) -> None:
        """``size`` rows; ``word()`` returns the sentence of each failed row by row index (called once)."""
        self._size = size
        self._word = word
        self._texts: tuple[str, ...] | None = None if word is not None else ("",) * size

    def texts(self) -> tuple[str, ...]:
        """Every row's reason, as a tuple (worded on the first call)."""
        if self._texts is None:
            listed = [""] * self._size
            for row, text in self._word().items():  # type: ignore[misc]
                listed[row] = text
            self._texts, self._word = tuple(listed), None
        return self._texts

    @overload
    def __getitem__(self, index: int) -> str: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[str, ...]: ...

    def __getitem__(self, index: int | slice) -> str | tuple[str, ...]:
        return self.texts()[index]

    def __len__(self) -> int:
        return self._size

    def __iter__(self) -> Iterator[str]:
        return iter(self.texts())

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Sequence) and not isinstance(other, str):
            return self.texts() == tuple(other)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"Reasons({self.texts()!r})"


@dataclass(frozen=True)
class IKBatchResult:
    """Results of :meth:`Crane.ik_batch`, as arrays.

    Attributes:
        q: ``(N, 7)`` configurations (failed rows as :class:`IKResult` ``q`` on failure).
        success: ``(N,)`` booleans.
        position_error: ``(N,)`` distances [m].
        reasons: ``N`` strings, empty where solved (a :class:`Reasons` from the closed form: worded when read).
        method: Backend name.
    """

    q: FloatArray
    success: np.ndarray
    position_error: FloatArray
    reasons: Sequence[str]
    method: str

    def __len__(self) -> int:
        return int(self.success.shape[0])


@dataclass(frozen=True)
class IKBranch:
    """One closed-form branch for a target (``Crane.ik_all``).

    Attributes:
        q: Configuration ``(7,)`` [rad, m]; finite, but outside the limits when ``within_limits`` is False.
        side: "front" (positive signed radius) or "over-the-top" (negative: boom folded back past the slew axis).
        slew_turns: ``n`` in ``slew = atan2(y, x) (+ pi) + 2 pi n``.
        knuckle: "up" (the higher knuckle) or "down".
        extension: Total telescope extension D [m].
        reachable: True when FK(q) is the target (within 1e-9 m): the law of cosines has a solution.
        within_limits: True when every joint is within its limits.
        position_error: Distance from FK(q) to the target [m].
    """

    q: FloatArray
    side: str
    slew_turns: int
    knuckle: str
    extension: float
    reachable: bool
    within_limits: bool
    position_error: float

    def __post_init__(self) -> None:
        _set(self, "q", read_only(self.q, "IKBranch q"))

    @property
    def success(self) -> bool:
        """Reachable and within the limits."""
        return self.reachable and self.within_limits
