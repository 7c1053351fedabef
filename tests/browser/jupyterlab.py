"""A JupyterLab server, a second kernel client, and notebook 01 driven in Chromium.

Shared by the browser test and ``benchmarks/widget_latency.py``. The server runs with its own
config, settings and runtime directories, so JupyterLab runs with its default settings.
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
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
NOTEBOOK = Path(__file__).resolve().parents[2] / "notebooks" / "01_silencer_disassembly.ipynb"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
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


def keyboard_notebook(directory: Path) -> Path:
    """A copy of notebook 01 switched to the keyboard device, as a user would, whose
    session goes on after a solution until Stop."""
    import nbformat

    notebook = nbformat.read(NOTEBOOK, as_version=4)
    (choice,) = [c for c in notebook.cells if c.source.startswith('DEVICE = "simulated"')]
    choice.source = choice.source.replace('"simulated"', '"keyboard"', 1)
    # the planner solves the silencer in seconds now: keep the session running after a
    # solution, so the keys pressed meanwhile still steer it (the Stop button ends it)
    (run,) = [c for c in notebook.cells if "session.start(time_limit=90)" in c.source]
    run.source = run.source.replace(
        "session.start(time_limit=90)", "session.start(time_limit=90, stop_on_solution=False)"
    )
    nbformat.write(notebook, directory / NOTEBOOK.name)
    return directory / NOTEBOOK.name


def cell_index(text: str, notebook: Path = NOTEBOOK) -> int:
    """The first code cell of notebook 01 (or ``notebook``) containing ``text``."""
    import nbformat

    cells = nbformat.read(notebook, as_version=4).cells
    return next(i for i, c in enumerate(cells) if c.cell_type == "code" and text in c.source)


@contextmanager
def chromium_page() -> Iterator:
    """A page of headless Chromium (Debian's, through ``executable_path``)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            yield browser.new_page(viewport={"width": 1400, "height": 1000})
        finally:
            browser.close()


def open_notebook(page, jupyter: Jupyter, notebook: Path = NOTEBOOK) -> None:
    """Open the notebook (01 by default) and wait for its kernel (accepting the notebook's
    kernel when a slow start makes JupyterLab ask for one)."""
    page.goto(f"{jupyter.url}/lab/tree/{notebook.name}?token={jupyter.token}")
    page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=120_000)
    idle = page.locator(".jp-Notebook-ExecutionIndicator[data-status='idle']")
    ask = page.locator(".jp-Dialog", has_text="Select Kernel")
    deadline = time.monotonic() + 120
    while not idle.count() and time.monotonic() < deadline:
        if ask.count():
            accept_kernel(ask)
        time.sleep(0.2)
    # the indicator may flip to busy right after its first idle (the kernel's start-up
    # requests, the widgets' comms) and take seconds on a loaded 2-core machine to come back
    idle.wait_for(timeout=max(15_000, 1000 * (deadline - time.monotonic())))


def accept_kernel(dialog) -> None:
    """Accept the notebook's kernel in JupyterLab's "Select Kernel" dialog (it may close by
    itself meanwhile, when the kernel comes up: then there is nothing to click)."""
    buttons = dialog.locator(".jp-Dialog-footer button")
    labels = [t.strip() for t in buttons.all_inner_texts()]
    accept = next((b for b in labels if b in ("Select", "Select Kernel", "Use Kernel")), None)
    if accept is None and labels:
        accept = labels[-1]  # JupyterLab puts the accepting button last
    if accept is None:
        return  # closed meanwhile
    from playwright.sync_api import Error

    try:
        buttons.filter(has_text=accept).first.click(timeout=5_000)
    except Error as exc:
        if dialog.count():
            raise AssertionError(
                f"cannot accept the kernel dialog {dialog.all_inner_texts()} (buttons {labels})"
            ) from exc


def run_code_cells(page, first: int, last: int, notebook: Path = NOTEBOOK) -> None:
    """Run each code cell from index ``first`` through ``last`` of notebook 01 (or
    ``notebook``): select it, Shift+Enter, wait until it ran (the meshcat iframe may take
    the keyboard focus meanwhile)."""
    import nbformat
    from playwright.sync_api import expect

    cells = nbformat.read(notebook, as_version=4).cells
    for i in range(first, last + 1):
        if cells[i].cell_type != "code":
            continue
        prompt = page.locator(".jp-Notebook .jp-Cell").nth(i).locator(".jp-InputPrompt")
        for _ in range(10):  # a press can be lost while the page is busy: press again
            dialogs = page.locator(".jp-Dialog")
            ask = page.locator(".jp-Dialog", has_text="Select Kernel")
            if ask.count():  # a slow kernel start under load: accept the notebook's kernel
                accept_kernel(ask)
                time.sleep(0.5)
            elif dialogs.count():
                raise AssertionError(f"JupyterLab shows a dialog: {dialogs.all_inner_texts()}")
            prompt.click()
            page.keyboard.press("Shift+Enter")
            try:  # queued or running ("[*]"), or done
                expect(prompt).not_to_have_text(re.compile(r"^\[ \]"), timeout=10_000)
                break
            except AssertionError:
                continue
        expect(prompt).to_have_text(re.compile(r"\[\d+\]"), timeout=300_000)  # it ran
