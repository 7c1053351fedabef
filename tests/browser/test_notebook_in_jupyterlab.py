"""Notebook 01 in a real JupyterLab (default settings) in headless Chromium: a person steers.

The test starts a Jupyter server, opens a copy of notebook 01 switched to the keyboard
device, runs its cells up to the session's start, then presses keys and drags the pad on
the widget while the planner runs, and asks the kernel (a second client on the same kernel)
what happened. Needs Debian's ``chromium`` (Playwright's own browser download is not
reachable here) and the test extra (``playwright``, ``jupyterlab``).
"""

from __future__ import annotations

import json
import time

import pytest

from .jupyterlab import (
    CHROMIUM,
    Jupyter,
    cell_index,
    chromium_page,
    keyboard_notebook,
    open_notebook,
    run_code_cells,
)

pytestmark = [
    pytest.mark.skipif(
        not CHROMIUM.exists(), reason="needs /usr/bin/chromium (Debian package chromium)"
    ),
    pytest.mark.timeout(900),
]


@pytest.fixture
def jupyter(tmp_path):
    keyboard_notebook(tmp_path)
    server = Jupyter(tmp_path)
    yield server
    server.close()


@pytest.fixture
def page():
    with chromium_page() as page:
        yield page


def status_of(widget) -> str:
    return widget.locator(".hpp-irrt-status").inner_text()


def test_a_person_steers_the_planner_from_the_notebook_with_jupyterlab_defaults(jupyter, page):
    open_notebook(page, jupyter)
    run_code_cells(page, 0, cell_index("session.start("))
    kernel = jupyter.kernel()
    try:
        assert kernel.value("type(device).__name__") == "NotebookDevice"
        assert kernel.value("session.running"), "the start cell should return, running"
        user_q = "session.user_state().q.tolist()"
        widget = page.locator(".hpp-irrt-joystick").first
        widget.locator(".hpp-irrt-help").click()  # focus the widget (not the pad)

        deadline = time.monotonic() + 120
        while kernel.value("session.user_state() is None") and time.monotonic() < deadline:
            time.sleep(0.2)  # the planner process loads the problem, then reports

        def settled() -> list[float]:
            """The user's configuration once it stopped moving (the release got through)."""
            q, deadline = kernel.value(user_q), time.monotonic() + 30
            while time.monotonic() < deadline:
                time.sleep(0.3)
                q, before = kernel.value(user_q), q
                if q == before:
                    return q
            raise AssertionError("the user's configuration never stopped moving")

        def hold(key: str, seconds: float = 1.0) -> None:
            page.keyboard.down(key)
            time.sleep(seconds)
            page.keyboard.up(key)

        q0 = settled()
        hold("KeyW")  # +y
        q1 = settled()
        hold("KeyD")  # +x
        q2 = settled()
        box = widget.locator(".hpp-irrt-pad").bounding_box()
        cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(cx, cy)
        page.mouse.down()
        page.mouse.move(cx, cy - 0.45 * box["height"], steps=5)  # the pad up: +y
        time.sleep(1.0)
        page.mouse.up()
        q3 = settled()
        # the kernel acknowledges the input (waited for: on a loaded machine an
        # acknowledgement may come a second or two after the user stopped moving)
        deadline, acknowledged = time.monotonic() + 15.0, status_of(widget)
        while "Python ✓" not in acknowledged and time.monotonic() < deadline:
            time.sleep(0.5)
            acknowledged = status_of(widget)
        assert "Python ✓" in acknowledged, acknowledged

        # a cell that blocks the kernel holds the widget's messages: the widget says so
        kernel.client.execute("import time; time.sleep(4)")
        time.sleep(0.5)
        page.keyboard.down("KeyA")
        time.sleep(2.0)
        blocked = status_of(widget)
        page.keyboard.up("KeyA")
        # once the cell has ended (4 s) the kernel takes the held messages: the widget
        # says so at its next acknowledgement (waited for: a loaded machine is slow)
        deadline = time.monotonic() + 20.0
        time.sleep(3.0)
        unblocked = status_of(widget)
        while "Python ✓" not in unblocked and time.monotonic() < deadline:
            time.sleep(0.5)
            unblocked = status_of(widget)

        latency = kernel.value("device.input_latency()")
        panel = page.locator(".widget-html", has_text="user activity").first
        live = panel.inner_text()  # the session's panel, updated by the kernel
        stop = page.get_by_role("button", name="Stop")
        stopped_by_button = stop.is_enabled()  # disabled: the session solved and ended
        if stopped_by_button:
            from playwright.sync_api import Error

            try:
                stop.click(timeout=10_000)
            except Error:  # it solved meanwhile, which disabled the button
                stopped_by_button = stop.is_enabled()
                assert not stopped_by_button
        deadline = time.monotonic() + 60
        while kernel.value("session.running") and time.monotonic() < deadline:
            time.sleep(0.5)
        ended = kernel.value(
            "[session.result().solution.stats.termination, session.result().device_stats]"
        )
        page.wait_for_timeout(1000)
        final = panel.inner_text()
        events = "session.result().planner.events"
        activity = kernel.value(f"[sum(e.state.activity > 0 for e in {events}), len({events})]")
        in_process = kernel.value("session._runner is not None")
    finally:
        kernel.run("session.stop(); import hpp_irrt.viewer; hpp_irrt.viewer.close_server()")
        kernel.client.stop_channels()

    print("input delays (ms):", json.dumps(latency))
    dx, dy = (q1[0] - q0[0], q1[1] - q0[1]), (q2[0] - q1[0], q2[1] - q1[1])
    assert dx[1] > 0.1 and abs(dx[0]) < 0.02 and abs(q1[2] - q0[2]) < 0.02, (q0, q1)  # W: +y
    assert dy[0] > 0.1 and abs(dy[1]) < 0.02 and abs(q2[2] - q1[2]) < 0.02, (q1, q2)  # D: +x
    assert q3[1] - q2[1] > 0.05 and abs(q3[0] - q2[0]) < 0.02, (q2, q3)  # the pad: +y
    guided, steps = activity
    assert steps > 50 and guided > 10, f"{guided} of {steps} planner steps saw user activity"
    assert latency["events"] >= 4
    assert "not reaching Python" in blocked and "Python ✓" in unblocked, (blocked, unblocked)
    termination, device_stats = ended
    # the Stop button ends a running session; one that solved the silencer first has ended
    assert termination == "stopped" if stopped_by_button else termination == "solved"
    assert not device_stats["disconnected"]
    assert in_process  # the planner ran in a process of its own: the kernel stayed free
    assert live.startswith("running") and " steps " in live, live
    assert final.startswith(termination), final
