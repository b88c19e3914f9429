"""The snippets of the README and of the docs pages it leads to run and print what the pages
say they print: the README's tour, ``docs/logs`` (a log), ``docs/simulation`` (any robot);
the tables of ``docs/certificate`` and ``docs/benchmarks`` are what the code computes."""

from __future__ import annotations

import re
import subprocess
import sys

from _pages import fenced, page, section

TOUR = "## A five-minute tour"


def test_usage_snippet_prints_what_readme_shows():
    usage = section("README", TOUR)
    code = re.search(r"```python\n(.*?)```", usage, re.S).group(1)
    expected = re.search(r"prints\n\n```text\n(.*?)```", usage, re.S).group(1)
    assert len(code.strip().splitlines()) <= 12
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    assert out == expected


def test_tour_log_snippet_prints_what_readme_shows(tmp_path):
    """The tour's second snippet: a simulated Panda pushed at its hand, logged, observed,
    and the contact found (about 10 s)."""
    tour = section("README", TOUR)
    code, expected = fenced(tour, "python")[1], fenced(tour, "text")[1]
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300,
        cwd=tmp_path,
    ).stdout  # fmt: skip
    assert out == expected


def test_robot_log_section_prints_what_readme_shows(tmp_path, monkeypatch, capsys):
    import shlex

    from ndo_pin.cli import main

    text = section("logs", "## Estimating on a log")
    blocks = re.findall(r"```(\w+)\n(.*?)```", text, re.S)
    commands = [code for kind, code in blocks if kind == "bash"]
    outputs = [code for kind, code in blocks if kind == "text"]
    monkeypatch.chdir(tmp_path)
    exec(blocks[0][1], {})  # records the log: panda_bag/ and friction.json
    capsys.readouterr()
    assert len(commands) == len(outputs) == 2
    for command, expected in zip(commands, outputs, strict=True):
        argv = shlex.split(command)
        assert argv[:3] == ["python", "-m", "ndo_pin"]
        assert main(argv[3:]) == 0
        assert capsys.readouterr().out == expected
    namespace = {"ndo_pin": __import__("ndo_pin"), "json": __import__("json")}
    namespace["arm"] = namespace["ndo_pin"].load_model("panda_arm")
    exec(blocks[-1][1], namespace)  # the Python equivalent runs too
    assert namespace["estimate"].f_hat.shape[1] == 7


def _block_after(marker: str) -> str:
    """The first ```text block after ``marker`` in the README."""
    text = page("README")
    return text[text.index(marker) :].split("```text\n", 1)[1].split("```", 1)[0]


def test_demo_block_is_what_the_demo_prints(capsys):
    from ndo_pin.cli import main

    assert main(["demo"]) == 0
    assert capsys.readouterr().out == _block_after("python -m ndo_pin demo")


def test_certificate_table_is_what_certify_computes():
    """docs/certificate's stability table, recomputed (about 3 s)."""
    import ndo_pin
    from ndo_pin.models.arm3r import eq22_bound

    text = section("certificate", "## Stability certificate")
    rows = re.findall(r"^\| (\d+) rad/s \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|$", text, re.M)
    assert len(rows) == 3
    model = ndo_pin.load_model("arm3r")
    for box, c_min, found, bound in rows:
        d = float(box)
        cert = ndo_pin.certify(model, gain=50.0, dq_max=[d, d, d])
        assert (f"{cert.c_min:.2f}", f"{cert.c_found:.2f}") == (c_min, found), box
        assert f"{eq22_bound((d, d, d)):.2f}" == bound, box
    per_rad = float(rows[0][1])  # c_min is linear in the velocity bound
    claim = re.search(r"c = 50 is certified up to about (\d+) rad/s", text)
    assert claim and int(claim.group(1)) == round(50.0 / per_rad)


def test_benchmark_table_is_bench_output_and_its_ratios_add_up():
    """The timings come from one ``python -m ndo_pin bench`` run: same columns as the
    command prints, and each ratio is the quotient of the row's own timings."""
    from ndo_pin.bench import BenchRow, format_table

    updates = section("benchmarks", "## Observer updates")
    header = format_table([]).splitlines()
    assert "\n".join(header) in updates
    number, ratio = r"([\d.]+)", r"[\d.]+×"
    cells = [r"(\w+)", r"(\d+)", number, number, ratio, number, number, ratio]
    rows = re.findall(r"^\| " + r" \| ".join(cells) + r" \|$", updates, re.M)
    assert len(rows) >= 3
    table = [BenchRow(name, int(nv), *(float(v) for v in values)) for name, nv, *values in rows]
    assert "\n".join(format_table(table).splitlines()[2:]) in updates  # ratios recomputed
    assert re.search(r"from one run of `python -m ndo_pin bench`", page("benchmarks"))


def test_batch_benchmark_block_is_bench_output_and_its_ratios_add_up():
    from ndo_pin.bench.batch import BatchBench, format_batch

    text = section("benchmarks", "## Batch estimation")
    block = re.search(r"```text\n(batch estimate vs update loop.*?)```", text, re.S).group(1)
    rows = re.findall(
        r"^  (\w+) +loop +([\d.]+) s \| estimate +([\d.]+) s \| +[\d.]+x faster \|"
        r" max \|Δf̂\| = ([\d.e+-]+) N·m$",
        block,
        re.M,
    )
    assert [name for name, *_ in rows] == ["ndo", "momentum"]
    table = [BatchBench(n, 10**6, 7, float(a), float(b), float(d)) for n, a, b, d in rows]
    assert format_batch(table) + "\n" == block  # the ratios are the row's own quotients
    assert table[0].speedup >= 3.0 and all(r.max_difference < 1e-12 for r in table)


def test_simulating_any_robot_snippet_runs(capsys):
    """The snippet runs and prints what it says: 3 s at 1 kHz (samples t = 0 … 3 s) of the
    Panda's 7 joints, both observers, and a non-zero contact torque during the push."""
    text = section("simulation", "## Simulating any robot")
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    exec(compile(code, "docs/simulation.md: Simulating any robot", "exec"), {})
    printed = capsys.readouterr().out
    assert printed.startswith("(3001, 7) ['NDO', 'momentum'] ["), printed
    torques = [float(v) for v in printed.split("[")[-1].strip(" ]\n").split()]
    assert len(torques) == 7 and max(abs(v) for v in torques) > 0.5, printed
