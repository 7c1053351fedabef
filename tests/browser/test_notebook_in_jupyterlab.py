"""Notebook 01 in a real JupyterLab (default settings) in headless Chromium: a person steers.

The test starts a Jupyter server (its own config, settings and runtime directories, so
JupyterLab runs with its defaults), opens a copy of notebook 01 switched to the keyboard
device, runs its cells up to the session's start, then presses keys and drags the pad on
the widget while the planner runs, and asks the kernel (a second client on the same kernel)
what happened. Needs Debian's ``chromium`` (Playwright's own browser download is not
reachable here) and the test extra (``playwright``, ``jupyterlab``).
"""

from __future__ import annotations

import json
import os
import re
import secrets
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
NOTEBOOK = Path(__file__).resolve().parents[2] / "notebooks" / "01_silencer_disassembly.ipynb"

pytestmark = [
    pytest.mark.skipif(
        not CHROMIUM.exists(), reason="needs /usr/bin/chromium (Debian package chromium)"
    ),
    pytest.mark.timeout(900),
]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Jupyter:
    """A JupyterLab server on a random port with a token, in a directory of its own."""

    def __init__(self, root: Path) -> None:
        self.root, self.port, self.token = root, free_port(), secrets.token_hex(16)
        self.runtime = root / ".runtime"
        env = dict(os.environ)
        for var, sub in (
            ("JUPYTER_CONFIG_DIR", ".config"),
            ("JUPYTERLAB_SETTINGS_DIR", ".settings"),
            ("JUPYTERLAB_WORKSPACES_DIR", ".workspaces"),
            ("JUPYTER_RUNTIME_DIR", ".runtime"),
        ):
            env[var] = str(root / sub)
        command = [sys.executable, "-m", "jupyterlab", "--no-browser", f"--port={self.port}"]
        command += ["--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={self.token}"]
        command += [f"--ServerApp.root_dir={root}"]
        if os.geteuid() == 0:
            command.append("--allow-root")
        self.log = (root / "server.log").open("w")
        self.process = subprocess.Popen(command, env=env, stdout=self.log, stderr=self.log)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            try:
                self.api("status")
                return
            except OSError:
                time.sleep(0.2)
        raise AssertionError(f"no Jupyter server: {(root / 'server.log').read_text()}")

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def api(self, path: str, method: str = "GET"):
        request = urllib.request.Request(f"{self.url}/api/{path}?token={self.token}", method=method)
        with urllib.request.urlopen(request, timeout=5) as response:
            body = response.read()
        return json.loads(body) if body else None

    def kernel(self) -> Kernel:
        (session,) = self.api("sessions")
        return Kernel(self.runtime / f"kernel-{session['kernel']['id']}.json")

    def close(self) -> None:
        for kernel in self.api("kernels"):
            self.api(f"kernels/{kernel['id']}", "DELETE")
        self.process.terminate()
        try:
            self.process.wait(30)
        except subprocess.TimeoutExpired:
            self.process.kill()
        self.log.close()


class Kernel:
    """A second client of the notebook's kernel: runs code there, returns its stdout."""

    def __init__(self, connection_file: Path) -> None:
        from jupyter_client import BlockingKernelClient

        self.client = BlockingKernelClient(connection_file=str(connection_file))
        self.client.load_connection_file()
        self.client.start_channels()

    def run(self, code: str, timeout: float = 60) -> str:
        msg_id = self.client.execute(code)
        out, deadline = [], time.monotonic() + timeout
        while time.monotonic() < deadline:
            msg = self.client.get_iopub_msg(timeout=timeout)
            if msg["parent_header"].get("msg_id") != msg_id:
                continue
            kind = msg["msg_type"]
            if kind == "stream":
                out.append(msg["content"]["text"])
            elif kind == "error":
                raise AssertionError("\n".join(msg["content"]["traceback"]))
            elif kind == "status" and msg["content"]["execution_state"] == "idle":
                return "".join(out)
        raise AssertionError(f"the kernel did not answer within {timeout} s: {code}")

    def value(self, expression: str):
        return json.loads(self.run(f"import json as _j; print(_j.dumps({expression}))"))


@pytest.fixture
def jupyter(tmp_path):
    import nbformat

    notebook = nbformat.read(NOTEBOOK, as_version=4)
    (choice,) = [c for c in notebook.cells if c.source.startswith('DEVICE = "simulated"')]
    choice.source = choice.source.replace('"simulated"', '"keyboard"', 1)  # as a user would
    nbformat.write(notebook, tmp_path / NOTEBOOK.name)
    server = Jupyter(tmp_path)
    yield server
    server.close()


@pytest.fixture
def page():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=str(CHROMIUM),
            args=[
                "--no-sandbox",
                "--use-gl=angle",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
            ],
        )
        yield browser.new_page(viewport={"width": 1400, "height": 1000})
        browser.close()


START_CELL = "session.start("


def run_cells_up_to_the_start(page, jupyter) -> None:
    """Run each code cell through the one that starts the session: select it, Shift+Enter,
    wait for the kernel (the meshcat iframe may take the keyboard focus meanwhile)."""
    import nbformat
    from playwright.sync_api import expect

    cells = nbformat.read(NOTEBOOK, as_version=4).cells
    last = next(i for i, c in enumerate(cells) if c.cell_type == "code" and START_CELL in c.source)
    page.goto(f"{jupyter.url}/lab/tree/{NOTEBOOK.name}?token={jupyter.token}")
    page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=120_000)
    idle = ".jp-Notebook-ExecutionIndicator[data-status='idle']"
    page.wait_for_selector(idle, timeout=120_000)
    for i, cell in enumerate(cells[: last + 1]):
        if cell.cell_type != "code":
            continue
        prompt = page.locator(".jp-Notebook .jp-Cell").nth(i).locator(".jp-InputPrompt")
        prompt.click()
        page.keyboard.press("Shift+Enter")
        expect(prompt).to_have_text(re.compile(r"\[\d+\]"), timeout=300_000)  # it ran


def status_of(widget) -> str:
    return widget.locator(".hpp-irrt-status").inner_text()


def test_a_person_steers_the_planner_from_the_notebook_with_jupyterlab_defaults(jupyter, page):
    run_cells_up_to_the_start(page, jupyter)
    kernel = jupyter.kernel()
    try:
        assert kernel.value("type(device).__name__") == "NotebookDevice"
        assert kernel.value("session.running"), "the start cell should return, running"
        user_q = "session.source.last.q.tolist()"
        widget = page.locator(".hpp-irrt-joystick").first
        widget.locator(".hpp-irrt-help").click()  # focus the widget (not the pad)
        q0 = kernel.value(user_q)

        def hold(key: str, seconds: float = 1.0) -> None:
            page.keyboard.down(key)
            time.sleep(seconds)
            page.keyboard.up(key)
            time.sleep(0.4)  # the release reaches the device, the planner reads it

        hold("KeyW")  # +y
        q1 = kernel.value(user_q)
        hold("KeyD")  # +x
        q2 = kernel.value(user_q)
        box = widget.locator(".hpp-irrt-pad").bounding_box()
        cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(cx, cy)
        page.mouse.down()
        page.mouse.move(cx, cy - 0.45 * box["height"], steps=5)  # the pad up: +y
        time.sleep(1.0)
        page.mouse.up()
        time.sleep(0.4)
        q3 = kernel.value(user_q)
        assert "Python ✓" in status_of(widget)  # the kernel acknowledged the input

        # a cell that blocks the kernel holds the widget's messages: the widget says so
        kernel.client.execute("import time; time.sleep(4)")
        time.sleep(0.5)
        page.keyboard.down("KeyA")
        time.sleep(2.0)
        blocked = status_of(widget)
        page.keyboard.up("KeyA")
        time.sleep(3.0)
        unblocked = status_of(widget)

        activity = kernel.value(
            "[sum(e.state.activity > 0 for e in session.planner.events), "
            "len(session.planner.events)]"
        )
        latency = kernel.value("device.input_latency()")
        page.get_by_role("button", name="Stop").click()
        deadline = time.monotonic() + 60
        while kernel.value("session.running") and time.monotonic() < deadline:
            time.sleep(0.5)
        ended = kernel.value(
            "[session.result().solution.stats.termination, session.result().device_stats]"
        )
        kernel.run("import hpp_irrt.viewer; hpp_irrt.viewer.close_server()")
    finally:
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
    assert termination == "stopped" and not device_stats["disconnected"]
