"""No NaN or infinity passes silently: where the first non-finite value of an array lies.

Every reader of stored numbers (episode files, importers, processed datasets, latent maps)
calls :func:`require_finite` on what it read, and names its file in the error; integer
arrays (camera frames, binary images) are finite by type and pass at once.
"""

from __future__ import annotations

import numpy as np


class NonFiniteError(ValueError):
    """An array holds a NaN or an infinity; the message names what and the first index.

    Attributes:
        index: The first non-finite element's index (C order), one entry per axis.
        value: That element (``nan``, ``inf`` or ``-inf``).
    """

    def __init__(self, what: str, index: tuple[int, ...], value: float) -> None:
        self.index = index
        self.value = value
        where = index[0] if len(index) == 1 else index
        super().__init__(f"{what}: non-finite value {value} at index {where}")


def first_non_finite(values: np.ndarray) -> tuple[int, ...] | None:
    """The index of the first NaN or infinity of ``values`` in C order, ``None`` if none.

    Args:
        values: Any array, e.g. ``(N, 12)`` poses; integer and boolean arrays have none.

    Returns:
        One index per axis of ``values``, or ``None``.
    """
    values = np.asarray(values)
    if not np.issubdtype(values.dtype, np.inexact):
        return None
    bad = ~np.isfinite(values)
    if not bad.any():
        return None
    return tuple(int(i) for i in np.unravel_index(int(np.argmax(bad)), values.shape))


def require_finite(values: np.ndarray, what: str, offset: int = 0) -> None:
    """Raise :class:`NonFiniteError` naming ``what`` if ``values`` holds a NaN or infinity.

    Args:
        values: The array read, ``(N, ...)``.
        what: What it is, e.g. ``"stream 'proprio'"`` (callers add the file).
        offset: Index of ``values``' first row in the whole array (for a slice read), added
            to the reported first axis.

    Raises:
        NonFiniteError: At the first non-finite element.
    """
    index = first_non_finite(values)
    if index is not None:
        value = float(np.asarray(values)[index])
        raise NonFiniteError(what, (index[0] + offset, *index[1:]), value)
