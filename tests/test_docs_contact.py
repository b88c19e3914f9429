"""docs/contact.md's first example prints what the page shows, and its prose's numbers hold."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
from _pages import blocks, page


def test_the_contact_page_s_example_prints_what_it_shows(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    text = page("contact")
    found = [b for b in blocks(text) if b.runner == "tests/test_docs_contact.py"]
    assert [b.kind for b in found] == ["python", "python"]
    shown = re.findall(r"```python\n.*?```\n\nprints\n\n```text\n(.*?)```", text, re.S)
    namespace: dict = {"__name__": "__docs__"}
    for block, expected in zip(found, shown[:2], strict=True):
        exec(compile(block.code, f"contact.md:{block.line}", "exec"), namespace)
        assert capsys.readouterr().out == expected
    # "the one found is on link 6's surface 2.5 cm from" the force's line of action
    model, log = namespace["model"], namespace["log"]
    (event,) = namespace["ndo_pin"].detect_contacts(
        namespace["estimate"], quiet=(0.5, 2.0), model=model, log=log, localize=True
    )
    data = model.createData()
    pin.framesForwardKinematics(model, data, log.q[np.searchsorted(log.t, 2.7)])
    origin = data.oMf[model.getFrameId("panda_link6")].translation
    assert "(0.163, −0.141, 0.958) m" in text
    np.testing.assert_allclose(origin, [0.163, -0.141, 0.958], atol=5e-4)
    off_line = np.linalg.norm(event.point[:2] - origin[:2])
    assert 0.02 <= off_line <= 0.03, off_line
