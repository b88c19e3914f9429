"""Log-file fuzzing: no damaged copy of a log the package wrote (CSV, Parquet, ROS 2 sqlite3
and MCAP, ROS 1; truncated, bit-flipped, mutated) may crash, hang, raise anything but an
NdoError, or read as other numbers without counting dropped rows or warning that the file was
edited (``tests/_fuzz_logs.py`` has the damage, the worker subprocesses and the oracle).

CI runs 12 seeded cases per category (15 categories, about 30 s on an idle machine); a
longer run: ``NDO_FUZZ_LOG_EXAMPLES=200 pytest -s tests/test_fuzz_logs.py`` (the tally is printed
with ``-s``), or ``python tests/_fuzz_logs.py 200 SEED``.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

from _fuzz_logs import BAD_OUTCOMES, CATEGORIES, run_cases, table, tally, write_cases

EXAMPLES = int(os.environ.get("NDO_FUZZ_LOG_EXAMPLES", "12"))
README = (Path(__file__).resolve().parents[1] / "docs" / "reliability.md").read_text()


def _controls(folder: Path, original: Path) -> list[tuple[str, Path, Path]]:
    """Damage the digest cannot see because it was removed: the oracle must count it."""
    lines = original.read_text().split("\n")
    lines[0] = re.sub(r" sha256=\w+", "", lines[0])
    changed = list(lines)
    fields = changed[5].split(",")
    fields[2] = repr(float(fields[2]) + 1e-3)  # a position, silently other
    changed[5] = ",".join(fields)
    dropped = list(lines)
    dropped[5] = ",".join([*fields[:2], "nan", *fields[3:]])  # a NaN row: dropped and counted
    cases = []
    for name, text, category in (("silent", changed, "control/silent"),
                                 ("dropped", dropped, "control/cleaned")):  # fmt: skip
        (folder / name).mkdir()
        (folder / name / "log.csv").write_text("\n".join(text))
        cases.append((category, folder / name / "log.csv", original))
    return cases


def test_no_damaged_log_crashes_hangs_escapes_or_reads_wrong(tmp_path):
    cases = write_cases(tmp_path, EXAMPLES, seed=int(os.environ.get("NDO_FUZZ_SEED", "0")))
    original = next(c[2] for c in cases if c[0].startswith("csv/"))
    shutil.rmtree(tmp_path / "controls", ignore_errors=True)
    (tmp_path / "controls").mkdir()
    results = run_cases(cases + _controls(tmp_path / "controls", original))
    controls = {r["category"]: r["outcome"] for r in results if "control" in r["category"]}
    results = [r for r in results if "control" not in r["category"]]
    counts = tally(results)
    print("\n" + table(counts))
    # The harness sees a silently wrong read, and tells a counted one from it.
    assert controls == {"control/silent": "silent", "control/cleaned": "cleaned"}
    bad = [r for r in results if r["outcome"] in BAD_OUTCOMES]
    assert not bad, f"expected only refused or faithful reads, got {len(bad)}: {bad[:5]}"
    assert len(results) == EXAMPLES * len(CATEGORIES)
    for category in CATEGORIES:  # an edited CSV of ndo_pin's own is read with a warning
        caught = counts[category]["refused"] + counts[category]["warned"]
        assert caught > 0, f"no {category} case was refused or warned about"
    if EXAMPLES == 12:  # the CI run is the one docs/reliability.md counts
        stated = re.search(r"test_fuzz_logs.py` reads (\d+) damaged copies", README)
        assert stated and len(results) == int(stated[1])
