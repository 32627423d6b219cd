"""Read a trackdyn recording back with the real Rerun client and report what it holds.

Usage: python readback.py FILE.rrd

Prints one JSON object on stdout (the Rust test `tests/recording.rs` makes the assertions):

- `timelines`: the index columns of the recording;
- `entities`: for every entity path, `time_rows` (rows on the `time` timeline; 0 for static
  only), `static` (whether it has static data), and the distinct `time` and `step` values;
- `max_abs`: for every `/plots/...` entity, the max |value| of each series (instance) over
  all rows, NaN ignored;
- `series`: for `/plots/midspan/displacement_m`, the first and last rows;
- `properties`: the recording properties (`/__properties/run`), one value each;
- `texts`: the text of every static `TextDocument` (the scenario as run, the summary);
- `labels`: the static labels of every entity that has them (e.g. the faults);
- `digest`: for every entity, a SHA-256 of its values (temporal rows in time order, then the
  static row), without the recording's own start time: equal digests mean the same recorded
  values.

Needs `rerun-sdk[datafusion]==0.36.3`.
"""

import hashlib
import json
import math
import sys

from rerun.experimental import RrdReader

IGNORED_FOR_DIGEST = {"property:RecordingInfo:start_time"}


def cells(table, name):
    return table.column(name).to_pylist()


def flatten(v):
    if isinstance(v, (list, tuple)):
        for x in v:
            yield from flatten(x)
    else:
        yield v


def main(path):
    store = RrdReader(path).stream().collect()
    schema = store.schema()
    timelines = sorted(c.name for c in schema.index_columns())
    report = {
        "timelines": timelines,
        "entities": {},
        "max_abs": {},
        "series": {},
        "properties": {},
        "digest": {},
        "texts": {},
        "labels": {},
    }
    for entity in sorted(str(e) for e in schema.entity_paths()):
        h = hashlib.sha256()
        info = {"time_rows": 0, "static": False, "distinct_times": 0, "steps": []}
        temporal = store.reader(index="time", contents=entity).to_arrow_table()
        comp = [n for n in temporal.column_names if n.startswith(entity + ":")]
        if temporal.num_rows > 0 and comp:
            # Rows that carry data of this entity on the timeline.
            columns = {n: cells(temporal, n) for n in comp}
            has = [
                any(columns[n][i] is not None for n in comp) for i in range(temporal.num_rows)
            ]
            times = [t for t, k in zip(cells(temporal, "time"), has) if k]
            steps = [s for s, k in zip(cells(temporal, "step"), has) if k]
            info["time_rows"] = sum(has)
            info["distinct_times"] = len(set(times))
            info["steps"] = [min(steps), max(steps)] if steps else []
            for n in sorted(comp):
                col = [c for c, k in zip(columns[n], has) if k]
                h.update(n.encode())
                h.update(repr(col).encode())
                if entity.startswith("/plots/") and n.endswith("Scalars:scalars"):
                    width = max(len(c) for c in col if c is not None)
                    report["max_abs"][entity] = [
                        max(
                            (abs(c[k]) for c in col if c is not None and not math.isnan(c[k])),
                            default=None,
                        )
                        for k in range(width)
                    ]
                    if entity == "/plots/midspan/displacement_m":
                        report["series"][entity] = {"first": col[0], "last": col[-1]}
        static = store.reader(index=None, contents=entity).to_arrow_table()
        snames = [n for n in static.column_names if n.startswith(entity + ":")]
        if static.num_rows > 0 and any(cells(static, n)[0] is not None for n in snames):
            info["static"] = True
            for n in sorted(snames):
                h.update(n.encode())
                h.update(repr(cells(static, n)[0]).encode())
                if n.endswith("TextDocument:text"):
                    report["texts"][entity] = "".join(flatten(cells(static, n)[0]))
                if n.endswith(":labels") and cells(static, n)[0] is not None:
                    report["labels"][entity] = list(flatten(cells(static, n)[0]))
        report["entities"][entity] = info
        report["digest"][entity] = h.hexdigest()
    # The recording properties (static, under /__properties).
    props = store.reader(index=None, contents="/__properties/**").to_arrow_table()
    h = hashlib.sha256()
    for n in sorted(props.column_names):
        if not n.startswith("property:") or n in IGNORED_FOR_DIGEST or props.num_rows == 0:
            continue
        v = cells(props, n)[0]
        h.update(n.encode())
        h.update(repr(v).encode())
        if n.startswith("property:run:"):
            vals = list(flatten(v))
            report["properties"][n.split(":", 2)[2]] = vals[0] if len(vals) == 1 else vals
    report["digest"]["/__properties"] = h.hexdigest()
    json.dump(report, sys.stdout, indent=1, allow_nan=True)
    print()


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
