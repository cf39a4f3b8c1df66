"""Reading a recorded CSV safely: encodings, field counts, numeric cells, time stamps.

Every reader of :mod:`segdmp.io` goes through these functions, so a file is refused the same way
whatever it was meant to be:

- **Not UTF-8 text.** The first bytes name what the file is when it is not text: gzip
  (``1f 8b``), a zip archive (``PK``: an ``.npz`` demonstration?), UTF-16 or UTF-32 (a byte-order
  mark, or NUL bytes without one). A UTF-8 byte-order mark (as spreadsheets write) is accepted.
  Any other undecodable byte is reported with its line.
- **Ragged rows.** Every data line must have as many fields as the header.
- **Cells.** A numeric column's first empty, non-numeric, NaN or infinite cell is an error naming
  the column and the line (line 1 is the header).
- **Time stamps** (:func:`stamps_to_seconds`): seconds from the first row, whatever the log
  wrote. Plain numbers are epoch stamps when they fall in the years 2000-2100 in s, ms, us or ns
  (converted; the unit is recorded), else seconds from an arbitrary origin; date-time strings
  (``2026-01-14 21:12:17.933``, ISO 8601) are wall-clock stamps. Stamps must strictly increase.
  Then the **time-scale check** (:func:`segdmp._units.check_time_scale`): a median step longer
  than 1 s (a rate below 1 Hz) or shorter than 10 us, or a recording longer than 24 h, is no
  demonstration; the error names the unit that would make the stamps plausible
  (``time_unit="ms"``).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from segdmp import _units
from segdmp._units import TIME_UNITS
from segdmp.data import DemonstrationError

__all__ = [
    "MAX_LOG_BYTES",
    "TIME_UNITS",
    "read_csv_table",
    "numeric_column",
    "stamps_to_seconds",
    "check_time_scale",
]

MAX_LOG_BYTES = 512 * 1024 * 1024
"""Largest CSV file read (an hour of a 1 kHz log with 20 columns is about 300 MB)."""
_EPOCH_2000_S, _EPOCH_2100_S = 946_684_800.0, 4_102_444_800.0


def _decode(path: Path, what: str) -> str:
    where = str(path)
    if not path.is_file():
        raise DemonstrationError(f"{where}: no such {what}")
    size = path.stat().st_size
    if size > MAX_LOG_BYTES:
        raise DemonstrationError(
            f"{where}: {size / 1e6:.0f} MB is over the {MAX_LOG_BYTES / 1e6:.0f} MB a {what} may "
            "have; split the recording"
        )
    data = path.read_bytes()
    head = data[:4]
    if head[:2] == b"\x1f\x8b":
        raise DemonstrationError(
            f"{where}: gzip-compressed, not a UTF-8 text CSV; decompress it first (gunzip)"
        )
    if head[:4] == b"PK\x03\x04":
        raise DemonstrationError(
            f"{where}: a zip archive, not a UTF-8 text CSV (a demonstration .npz is read with "
            "segdmp.data.Demonstration.load)"
        )
    if head[:4] in (b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff"):
        raise DemonstrationError(f"{where}: UTF-32 text, not UTF-8; save the CSV as UTF-8")
    if head[:2] in (b"\xff\xfe", b"\xfe\xff") or b"\x00" in data[:4096]:
        raise DemonstrationError(
            f"{where}: UTF-16 text (or binary data), not a UTF-8 text CSV; save it as UTF-8"
        )
    if head[:3] == b"\xef\xbb\xbf":
        data = data[3:]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        raise DemonstrationError(
            f"{where}: not UTF-8 text: byte 0x{data[err.start]:02x} at line {line}; save the "
            "CSV as UTF-8"
        ) from err


def _sniff_delimiter(header: str) -> str:
    """The delimiter that splits the header into the most fields (a comma on a tie)."""
    counts = {d: header.count(d) for d in (",", ";", "\t")}
    best = max(counts, key=lambda d: (counts[d], d == ","))
    if counts[best] == 0 and len(header.split()) > 1:
        return " "
    return best


def read_csv_table(path: str | Path, what: str, delimiter: str | None = ","):
    """A CSV file as a pandas DataFrame of stripped strings, after the module's checks.

    Parameters
    ----------
    path : path-like
    what : str
        What the file should be ("pose log"), for the messages.
    delimiter : str or None
        Field separator; None guesses it from the header (comma, semicolon, tab or spaces).

    Returns
    -------
    table : DataFrame
        One str column per header field (names stripped).
    lines : (rows,) int array
        The file line of each row (the header is line 1).
    """
    import pandas as pd

    path = Path(path)
    where = str(path)
    text = _decode(path, what)
    first = text.split("\n", 1)[0]
    if not first.strip():
        raise DemonstrationError(f"{where}: the file is empty (no header line)")
    sep = _sniff_delimiter(first) if delimiter is None else delimiter
    reader = csv.reader(io.StringIO(text), delimiter=sep, skipinitialspace=sep == " ")
    header = next(reader, [])
    for row in reader:
        if row and len(row) != len(header):
            raise DemonstrationError(
                f"{where}: line {reader.line_num} has {len(row)} fields, the header has "
                f"{len(header)}"
            )
    try:
        table = pd.read_csv(
            io.StringIO(text),
            sep=sep,
            dtype=str,
            keep_default_na=False,
            skipinitialspace=True,
            skip_blank_lines=True,
        )
    except pd.errors.EmptyDataError as err:
        raise DemonstrationError(f"{where}: the file is empty (no header line)") from err
    except pd.errors.ParserError as err:
        raise DemonstrationError(f"{where}: not a readable CSV file ({err})") from err
    table.columns = [str(c).strip() for c in table.columns]
    duplicated = sorted({c for c in table.columns if list(table.columns).count(c) > 1})
    if duplicated:
        raise DemonstrationError(f"{where}: column(s) {duplicated} appear more than once")
    for column in table.columns:
        table[column] = table[column].astype(str).str.strip()
    return table, np.arange(len(table)) + 2


def numeric_column(table, column: str, lines: np.ndarray, where: str) -> np.ndarray:
    """A column as float64; the first empty, non-numeric or NaN cell is an error."""
    import pandas as pd

    text = table[column]
    values = pd.to_numeric(text, errors="coerce").to_numpy(dtype=np.float64)
    bad = ~np.isfinite(values)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        cell = text.iloc[k]
        if cell == "":
            problem = "empty cell"
        elif cell.lower() in ("nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity"):
            problem = f"{cell!r} (NaN or infinity) is not a usable value"
        else:
            problem = f"{cell!r} is not a number"
        raise DemonstrationError(f"{where}: column {column!r}, line {lines[k]}: {problem}")
    return values


def check_time_scale(t_s: np.ndarray, where: str, column: str = "timestamp") -> None:
    """Refuse times whose median step or whole duration no recording has
    (:func:`segdmp._units.check_time_scale`), naming the file and column."""
    _units.check_time_scale(
        t_s, f"{where}: column {column!r}", DemonstrationError, unit_option="time_unit"
    )


def stamps_to_seconds(
    column, lines: np.ndarray, where: str, time_unit: str = "auto", name: str = "timestamp"
) -> tuple[np.ndarray, str, str | None]:
    """Seconds from the first row, the kind of stamp, and the wall-clock start (if any).

    Parameters
    ----------
    column : pandas Series of str
        The stamps as written.
    lines : (rows,) int array
        File line of each row, for messages.
    time_unit : {"auto", "s", "ms", "us", "ns"}
        The unit of numeric stamps; ``"auto"`` follows the module docstring.

    Returns
    -------
    t_s : (rows,) float64
        Strictly increasing, ``t_s[0] == 0``, checked by :func:`check_time_scale`.
    kind : str
        ``"seconds"``, ``"epoch_s"``, ``"epoch_ms"``, ``"epoch_us"``, ``"epoch_ns"``,
        ``"milliseconds"`` ... or ``"wall_clock"``.
    start : str or None
        The first stamp as written, for wall-clock and epoch stamps.
    """
    import pandas as pd

    if time_unit != "auto" and time_unit not in TIME_UNITS:
        raise ValueError(
            f"time_unit must be 'auto' or one of {list(TIME_UNITS)}, got {time_unit!r}"
        )
    text = column.astype(str).str.strip()
    numbers = pd.to_numeric(text, errors="coerce").to_numpy(dtype=np.float64)
    if np.isfinite(numbers[0]):  # the first stamp decides: numbers or date-time strings
        bad = ~np.isfinite(numbers)
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise DemonstrationError(
                f"{where}: column {name!r}, line {lines[k]}: {text.iloc[k]!r} is not a number "
                "(the file's first stamp is a number)"
            )
        t_s, kind, start = _numeric_stamps(text, numbers, time_unit)
    else:
        stamps = pd.to_datetime(text, format="ISO8601", errors="coerce")
        bad = stamps.isna().to_numpy()
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise DemonstrationError(
                f"{where}: column {name!r}, line {lines[k]}: {text.iloc[k]!r} is neither a "
                "number nor a date-time like '2026-01-14 21:12:17.933'"
            )
        # integer nanoseconds keep millisecond stamps exact; float seconds only after the difference
        ns = stamps.to_numpy(dtype="datetime64[ns]").astype(np.int64)
        t_s, kind, start = (ns - ns[0]) / 1e9, "wall_clock", text.iloc[0]
    dt = np.diff(t_s)
    if np.any(dt <= 0):
        k = int(np.flatnonzero(dt <= 0)[0])
        problem = "repeated" if dt[k] == 0 else "unsorted (time goes backwards)"
        raise DemonstrationError(
            f"{where}: column {name!r}, lines {lines[k]} and {lines[k + 1]}: {problem} stamps "
            f"({text.iloc[k]!r}, {text.iloc[k + 1]!r}); times must strictly increase"
        )
    check_time_scale(t_s, where, name)
    return t_s, kind, start


def _numeric_stamps(
    text, numbers: np.ndarray, time_unit: str
) -> tuple[np.ndarray, str, str | None]:
    first = float(numbers[0])
    unit, epoch = time_unit, False
    if time_unit == "auto":
        unit = "s"
        for candidate, per_second in TIME_UNITS.items():
            if _EPOCH_2000_S <= abs(first) / per_second <= _EPOCH_2100_S:
                unit, epoch = candidate, True
                break
    else:
        epoch = _EPOCH_2000_S <= abs(first) / TIME_UNITS[unit] <= _EPOCH_2100_S
    per_second = TIME_UNITS[unit]
    integers = text.str.fullmatch(r"[+-]?\d{1,18}").all()
    if integers:  # exact differences for ns stamps (float64 holds 1.7e18 only to 256 ns)
        values = text.astype(np.int64).to_numpy()
        t_s = (values - values[0]).astype(np.float64) / per_second
    else:
        t_s = (numbers - numbers[0]) / per_second
    names = {"s": "seconds", "ms": "milliseconds", "us": "microseconds", "ns": "nanoseconds"}
    kind = f"epoch_{unit}" if epoch else names[unit]
    start = text.iloc[0] if epoch else None
    return t_s, kind, start
