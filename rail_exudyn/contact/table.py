r"""Wheel–rail contact tables: the file format, its reader, and the natural cubic spline.

A contact table gives the contact geometry of one wheel of a symmetric profile pair against
the wheelset's lateral displacement y (the layout of the RSGEO tables read by DYTSI,
cooperrider-car.md §5.1; format and column meanings in docs/contact-table.md §1):

* a line starting with ``#``;
* a header line of double-quoted column names (the column count is taken from it);
* numeric rows, whitespace-separated, one per y, with y strictly increasing;
* several tables (one per contact point) may follow, each after its own ``#`` line; only
  one contact point per wheel is supported, so a second table is an error.

:func:`read_contact_table` validates a file and returns a :class:`ContactTable`;
every failure is a :class:`~rail_exudyn.errors.TableFileError` with a one-line message
naming the file and line. :class:`PiecewiseCubic` holds the natural cubic spline of the used
columns (built once with ``scipy.interpolate.CubicSpline(bc_type="natural")``) and evaluates it
on plain floats with :func:`bisect.bisect_right` for the hot path (docs/contact-table.md
eq. T1). Nothing here extrapolates: :meth:`PiecewiseCubic.values` is only called inside the
table's range (the caller checks, see :mod:`rail_exudyn.contact.table_wheelset`).
"""

import math
import os
import re
from bisect import bisect_right
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import TableFileError

__all__ = ["ContactTable", "PiecewiseCubic", "read_contact_table", "TABLE_COLUMNS",
           "USED_COLUMNS", "MIN_ROWS"]

#: Our names of the table columns, by position (cooperrider-car.md §5.1; docs/contact-table.md
#: table 1). Columns beyond the twelfth are read and ignored.
TABLE_COLUMNS = ("y", "normal_force", "contact_angle", "semi_axis_a", "semi_axis_b",
                 "contact_position", "rolling_radius", "c11", "c22", "c23", "contact_height",
                 "penetration")

#: The columns the contact model uses, in the order :meth:`PiecewiseCubic.values` returns them.
USED_COLUMNS = ("normal_force", "contact_angle", "semi_axis_a", "semi_axis_b",
                "contact_position", "rolling_radius", "c11", "c22", "c23", "penetration")

#: Fewest numeric rows accepted (a cubic spline through fewer points says nothing useful).
MIN_ROWS = 4

#: Columns that must be > 0 in every row (a contact needs load, penetration, an ellipse and a
#: radius; Kalker's coefficients are positive).
_POSITIVE = ("normal_force", "semi_axis_a", "semi_axis_b", "contact_position",
             "rolling_radius", "c11", "c22", "penetration")

_QUOTED = re.compile(r'"([^"]*)"')


@dataclass(frozen=True)
class ContactTable:
    """One validated contact table (one contact point per wheel), SI units.

    Attributes
    ----------
    source : str
        The file it was read from.
    header : tuple of str
        The quoted column names as written in the file.
    y : tuple of float
        Lateral wheelset displacement [m], strictly increasing, y[0] < 0 < y[-1].
    columns : tuple of tuple of float
        The values of :data:`TABLE_COLUMNS` (including y first), one tuple per column.
    """

    source: str
    header: tuple
    y: tuple
    columns: tuple

    def column(self, name):
        """The values of one column of :data:`TABLE_COLUMNS` as a numpy array."""
        return np.array(self.columns[TABLE_COLUMNS.index(name)])

    @property
    def y_limit(self):
        r"""Largest :math:`|y|` for which both wheels (at :math:`\pm y`) are inside [m]."""
        return min(-self.y[0], self.y[-1])

    def spline(self):
        """:class:`PiecewiseCubic` of the :data:`USED_COLUMNS`."""
        return PiecewiseCubic(self.y, [self.columns[TABLE_COLUMNS.index(n)]
                                       for n in USED_COLUMNS])

    def rolling_radius_spline(self):
        """scipy ``CubicSpline`` (natural) of the rolling radius r(y), for vector use."""
        return CubicSpline(np.array(self.y), self.column("rolling_radius"), bc_type="natural")


class PiecewiseCubic:
    r"""Natural cubic splines of several columns over one knot grid, evaluated in pure Python.

    The coefficients come from ``scipy.interpolate.CubicSpline(x, Y, bc_type="natural")``
    once; on interval :math:`[x_i, x_{i+1})` each column is

    .. math:: S(x) = c_0 + c_1 t + c_2 t^2 + c_3 t^3, \qquad t = x - x_i

    (docs/contact-table.md eq. T1), the interval found by :func:`bisect.bisect_right`, so the
    grid may be uniform or not. :math:`S` interpolates the knots, is C² and has
    :math:`S'' = 0` at both ends (natural end conditions).

    Parameters
    ----------
    knots : sequence of float
        Strictly increasing abscissae (at least 2).
    columns : sequence of sequences of float
        Ordinates, one sequence per column, each as long as ``knots``.
    """

    __slots__ = ("knots", "n_columns", "_rows", "_last")

    def __init__(self, knots, columns):
        x = np.asarray(knots, dtype=float)
        values = np.asarray(columns, dtype=float).T          # (n_knots, n_columns)
        c = CubicSpline(x, values, axis=0, bc_type="natural").c   # (4, n - 1, n_columns)
        self.knots = tuple(float(v) for v in x)
        self.n_columns = values.shape[1]
        # per interval: one (c0, c1, c2, c3) tuple per column
        self._rows = tuple(tuple((float(c[3, i, j]), float(c[2, i, j]), float(c[1, i, j]),
                                  float(c[0, i, j])) for j in range(self.n_columns))
                           for i in range(c.shape[1]))
        self._last = len(self._rows) - 1

    def pieces(self):
        """``(knots, rows)``: per interval, one ``(c0, c1, c2, c3)`` tuple per column (T1)."""
        return self.knots, self._rows

    def values(self, x):
        """The value of every column at ``x`` (inside the knot range), as a list."""
        i = bisect_right(self.knots, x) - 1
        if i > self._last:
            i = self._last
        elif i < 0:
            i = 0
        t = x - self.knots[i]
        t2 = t * t
        t3 = t2 * t
        return [c0 + t * c1 + t2 * c2 + t3 * c3 for c0, c1, c2, c3 in self._rows[i]]


def read_contact_table(path):
    """Read and validate a contact table file (format: docs/contact-table.md §1).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    ContactTable

    Raises
    ------
    TableFileError
        Unreadable file, no ``#`` line, no or malformed header, fewer than 12 columns, a row
        with the wrong number of values or a non-numeric / non-finite value, fewer than
        :data:`MIN_ROWS` rows, y not strictly increasing, y = 0 not inside the table, a
        non-positive value in a column that must be positive, or more than one table.
        The message is one line and names the file (and the line).
    """
    source = os.fspath(path)
    try:
        stat = os.stat(source)
    except OSError as exc:
        raise TableFileError(f"{source}: cannot read the contact table file "
                             f"({exc.strerror or exc}); expected a readable table file "
                             "(docs/contact-table.md)") from exc
    return _read_cached(os.path.abspath(source), source, stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=16)
def _read_cached(abspath, source, mtime_ns, size):
    """The table of a file, read once per (path, modification time, size)."""
    try:
        with open(abspath, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
    except UnicodeDecodeError as exc:
        raise TableFileError(f"{source}: not UTF-8 text ({exc.reason} at byte {exc.start}); "
                             "expected a text contact table") from exc
    except OSError as exc:
        raise TableFileError(f"{source}: cannot read the contact table file "
                             f"({exc.strerror or exc}); expected a readable table file") from exc
    return _parse(source, lines)


def _parse(source, lines):
    """Validate the lines of a table file; return a ContactTable."""
    numbered = [(k + 1, line.strip()) for k, line in enumerate(lines) if line.strip()]
    if not numbered:
        raise TableFileError(f"{source}: the file is empty; expected a '#' line, a header "
                             "of quoted column names and numeric rows")
    n_tables = sum(1 for _, line in numbered if line.startswith("#"))
    if not numbered[0][1].startswith("#"):
        raise TableFileError(f"{source}: line {numbered[0][0]}: {numbered[0][1][:40]!r}; "
                             "expected a line starting with '#' before the header")
    if n_tables > 1:
        raise TableFileError(f"{source}: {n_tables} tables ('#' lines), i.e. {n_tables} contact "
                             "points per wheel; expected one table (one contact point per "
                             "wheel is supported)")
    if len(numbered) < 2:
        raise TableFileError(f"{source}: no header line after '#'; expected a line of quoted "
                             "column names")
    header = _header(source, *numbered[1])
    rows = [_row(source, number, line, len(header)) for number, line in numbered[2:]]
    if len(rows) < MIN_ROWS:
        raise TableFileError(f"{source}: {len(rows)} numeric rows; expected at least "
                             f"{MIN_ROWS}")
    y = [r[0] for r in rows]
    for k in range(1, len(rows)):
        if not y[k] > y[k - 1]:
            raise TableFileError(f"{source}: line {numbered[k + 2][0]}: displacement "
                                 f"{y[k]!r} after {y[k - 1]!r}; expected the first column "
                                 "(y) strictly increasing")
    if not y[0] < 0.0 < y[-1]:
        raise TableFileError(f"{source}: displacement from {y[0]!r} to {y[-1]!r} m; expected "
                             "a range containing y = 0 (the left wheel at y and the right "
                             "wheel at -y are both looked up)")
    columns = tuple(tuple(r[j] for r in rows) for j in range(len(TABLE_COLUMNS)))
    for name in _POSITIVE:
        values = columns[TABLE_COLUMNS.index(name)]
        bad = next((k for k, v in enumerate(values) if not v > 0.0), None)
        if bad is not None:
            raise TableFileError(f"{source}: line {numbered[bad + 2][0]}: {name} = "
                                 f"{values[bad]!r} (column {TABLE_COLUMNS.index(name) + 1}); "
                                 "expected a value > 0")
    return ContactTable(source=source, header=header, y=tuple(y), columns=columns)


def _header(source, number, line):
    """The quoted column names of the header line."""
    names = tuple(_QUOTED.findall(line))
    rest = _QUOTED.sub("", line).strip()
    if not names or rest:
        raise TableFileError(f"{source}: line {number}: {line[:40]!r}; expected a header "
                             "of double-quoted column names after the '#' line")
    if len(names) < len(TABLE_COLUMNS):
        raise TableFileError(f"{source}: line {number}: {len(names)} column names; expected "
                             f"at least {len(TABLE_COLUMNS)} (y, normal force, contact angle, "
                             "semi-axes a and b, contact position, rolling radius, c11, c22, "
                             "c23, contact height, penetration)")
    return names


def _row(source, number, line, n_columns):
    """One numeric row as floats."""
    fields = line.split()
    if len(fields) != n_columns:
        raise TableFileError(f"{source}: line {number}: {len(fields)} values; expected "
                             f"{n_columns} (the header's column count)")
    out = []
    for text in fields:
        try:
            value = float(text)
        except ValueError as exc:
            raise TableFileError(f"{source}: line {number}: {text[:30]!r}; expected a "
                                 "number") from exc
        if not math.isfinite(value):
            raise TableFileError(f"{source}: line {number}: {text!r}; expected a finite "
                                 "number")
        out.append(value)
    return out
