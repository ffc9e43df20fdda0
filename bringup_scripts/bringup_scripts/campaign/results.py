"""A campaign's results: a journal of finished cases (rows.jsonl, one JSON row a line,
appended as each case ends, so a killed campaign loses none) and the tables made from it,
results.parquet and results.csv, in campaign order.

JSON writes a float by its shortest round-trip repr, so a row read back is bit for bit
the one written.
"""

import json
import os
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from bringup_scripts.campaign.cases import FAILED

JOURNAL, PARQUET, CSV = "rows.jsonl", "results.parquet", "results.csv"
FIRST_COLUMNS = ("case", "key", "status", "error")


class ResultStore:
    """The results folder `folder`: `done` {key: row} of the rows journalled so far."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)  # made by the first row or table written
        self.journal = self.folder / JOURNAL
        self.done = {}
        if self.journal.exists():
            for line in self.journal.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:  # the line a kill cut short
                    continue
                self.done[row["key"]] = row

    def finished(self, key: str) -> bool:
        """Whether the case `key` has a result to keep (a failed one is run again)."""
        row = self.done.get(key)
        return row is not None and row["status"] != FAILED

    def add(self, row: dict) -> None:
        """Journal `row` at once (flushed to the disk before the next case is reported)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        with self.journal.open("a+b") as f:
            # A campaign killed inside a write left a line without its end: end it, so
            # this row is not glued onto it (the torn line is skipped when read).
            if f.tell() > 0:
                f.seek(-1, os.SEEK_END)
                torn = f.read(1) != b"\n"
                f.seek(0, os.SEEK_END)
                if torn:
                    f.write(b"\n")
            f.write((json.dumps(row) + "\n").encode())
            f.flush()
            os.fsync(f.fileno())
        self.done[row["key"]] = row

    def write_tables(self, cases) -> pa.Table:
        """results.parquet and results.csv of the journalled rows of `cases` (Case list), in
        their order, with the case numbers of this campaign; the table."""
        rows = [dict(self.done[c.key], case=c.index) for c in cases if c.key in self.done]
        table = rows_table(rows)
        self.folder.mkdir(parents=True, exist_ok=True)
        for name, write in ((PARQUET, pq.write_table), (CSV, pa_csv.write_csv)):
            temporary = self.folder / f".{name}.partial"
            write(table, str(temporary))
            os.replace(temporary, self.folder / name)
        return table


def rows_table(rows: list[dict]) -> pa.Table:
    """The rows as one table: the key columns first, then the others as they first appear
    (a failed case's metrics are null)."""
    columns = list(FIRST_COLUMNS)
    for row in rows:
        columns += [name for name in row if name not in columns]
    return pa.table({name: [row.get(name) for row in rows] for name in columns})


def read_rows(folder: Path) -> list[dict]:
    """The rows of `folder`'s results.parquet, in its order."""
    return pq.read_table(Path(folder) / PARQUET).to_pylist()
