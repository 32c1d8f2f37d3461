"""A table as a dict of NumPy arrays, one per column, with to_markdown()."""


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


class Table(dict):
    """Columns by name, each a NumPy array of one row per entry: float64 for the numeric columns
    (NaN where a value does not apply: an empty CSV cell), str for the others. ``len(t)`` is the
    number of columns, ``t.rows`` the number of rows; ``t.to_markdown()`` the table as
    Markdown (numbers in 4 significant digits, NaN blank); ``t.row(i)`` one row as a dict."""

    @classmethod
    def from_csv(cls, text, text_columns=()):
        """The table of a CSV text with a header line (cadapt's summary.csv, sweep.csv): the
        columns named in text_columns, and any column holding a cell that is not a number, are
        str; the others float64."""
        import csv
        import io

        import numpy as np

        rows = list(csv.reader(io.StringIO(text)))
        if not rows:
            return cls()
        header, body = rows[0], rows[1:]
        for i, r in enumerate(body, start=2):
            if len(r) != len(header):
                raise ValueError(f"CSV line {i}: {len(r)} cells, the header has {len(header)}")
        t = cls()
        for j, name in enumerate(header):
            cells = [r[j] for r in body]
            numeric = name not in text_columns and all(c == "" or _is_number(c) for c in cells)
            if numeric:
                t[name] = np.array([float(c) if c != "" else np.nan for c in cells], dtype=float)
            else:
                t[name] = np.array(cells, dtype=str)
        return t

    @property
    def rows(self):
        return len(next(iter(self.values()))) if self else 0

    def row(self, i):
        return {k: v[i] for k, v in self.items()}

    def to_markdown(self):
        import numpy as np

        def cell(v):
            if isinstance(v, (float, np.floating)):
                return "" if np.isnan(v) else f"{v:.4g}"
            return str(v).replace("|", "\\|")

        names = list(self.keys())
        lines = ["| " + " | ".join(names) + " |",
                 "|" + "|".join("---:" if self[k].dtype.kind == "f" else "---" for k in names) + "|"]
        for i in range(self.rows):
            lines.append("| " + " | ".join(cell(self[k][i]) for k in names) + " |")
        return "\n".join(lines) + "\n"
