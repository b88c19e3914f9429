"""URDF mutation fuzzing: no mutated file may crash, hang, raise anything but an NdoError,
or load into a model that disagrees with the file (``tests/_fuzz_urdf.py`` has the
mutations, the worker subprocesses and the oracle).

CI runs 120 seeded mutations per category (30 of "sizes"), about 10 s; a longer run:
``NDO_FUZZ_EXAMPLES=2000 pytest tests/test_fuzz_urdf.py`` (the tally is printed with
``-s``), or ``python tests/_fuzz_urdf.py 2000 SEED``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from _fuzz_urdf import BAD_OUTCOMES, CATEGORIES, fuzz, run_cases, table, write_cases

EXAMPLES = int(os.environ.get("NDO_FUZZ_EXAMPLES", "120"))
README = (Path(__file__).resolve().parents[1] / "docs" / "reliability.md").read_text()


def test_no_mutated_urdf_crashes_hangs_escapes_or_loads_wrong():
    counts, results = fuzz(EXAMPLES, seed=int(os.environ.get("NDO_FUZZ_SEED", "0")))
    print("\n" + table(counts))
    bad = [r for r in results if r["outcome"] in BAD_OUTCOMES]
    assert not bad, f"expected only refused or faithful loads, got {len(bad)}: {bad[:5]}"
    for category in CATEGORIES:
        assert counts[category]["refused"] > 0, f"no {category} mutation was refused"
    assert sum(counts[c]["loaded"] for c in CATEGORIES) > 0  # not everything is refused
    if EXAMPLES == 120:  # the CI run is the one docs/reliability.md counts
        stated = re.search(r"test_fuzz_urdf.py` loads (\d+) seeded URDF mutations", README)
        assert len(results) == int(stated[1])


def test_the_harness_counts_crashes(tmp_path):
    # Pinocchio's own parser on the mutations ndo_pin refuses: some crash the worker (a
    # joint to a link that is already a child; a 5,000-link chain), and are counted, while
    # the run goes on with a new worker.
    cases = [c for c in write_cases(tmp_path, 12, seed=1) if c[0] in ("structure", "sizes")]
    results = run_cases(cases, loader="pinocchio")
    outcomes = {r["outcome"] for r in results}
    assert len(results) == len(cases)
    assert "crash" in outcomes, f"expected a crash from the raw parser, got {outcomes}"
