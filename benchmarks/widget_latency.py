"""Key-down to device sample in JupyterLab: the notebook's keyboard device, idle vs planning.

    python benchmarks/widget_latency.py [--presses 30]

Notebook 01 switched to the keyboard device runs in JupyterLab (default settings) in
headless Chromium (Debian's ``/usr/bin/chromium``), like ``tests/browser``. Playwright
presses W ``--presses`` times (held 150 ms, 250 ms apart: a key-down and a key-up each).
For every input event the widget sends the browser's event time; the device logs when the
message reached the kernel and when the device loop's first sample applied it (browser and
kernel share this machine's clock). Three phases, each with its device loop at 1 kHz in a
thread of the kernel:

- baseline: the kernel idle (the device loop alone, no planner);
- process: a session as the notebook's (with its live view), planning on the silencer in a
  process of its own (the default for a widget device) and on after a solution;
- thread: the same session with ``planner_process=False``: IRRT in a background thread of
  the kernel, holding its GIL;
- no view: the planner process, without the live meshcat view (whose rendering competes
  for the browser's time: with software GL, as here, it dominates).

Target: key-down to device sample ≤ 50 ms at the 95th percentile while planning.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.browser import jupyterlab as lab  # noqa: E402 - the repository's test helpers


def press(page, kernel, presses: int) -> dict:
    """Press W ``presses`` times on the focused widget; the input delays logged meanwhile."""
    page.locator(".hpp-irrt-joystick .hpp-irrt-help").first.click()
    kernel.run("from hpp_irrt.devices.notebook_device import InputLatency as _L")
    kernel.run("device.latency = _L()")
    for _ in range(presses):
        page.keyboard.down("KeyW")
        time.sleep(0.15)
        page.keyboard.up("KeyW")
        time.sleep(0.25)
    time.sleep(1.0)
    return kernel.value("device.input_latency()")


def session_phase(page, kernel, presses: int, name: str, arguments: str) -> dict:
    """Start a session ``name`` from the kernel (planning on after a solution), press, stop."""
    kernel.run(f"{name} = hpp_irrt.InteractiveSession(problem, device, seed=0{arguments})")
    kernel.run(f"{name}.start(time_limit=120, stop_on_solution=False)")
    kernel.run(f"while {name}.running and {name}.user_state() is None: time.sleep(0.1)")
    latency = press(page, kernel, presses)
    latency["planning at the end"] = kernel.value(f"{name}.running")
    kernel.run(f"{name}.stop(); {name}.wait()")
    return latency


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presses", type=int, default=30)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as directory:
        lab.keyboard_notebook(Path(directory))
        jupyter = lab.Jupyter(Path(directory))
        try:
            with lab.chromium_page() as page:
                lab.open_notebook(page, jupyter)
                lab.run_code_cells(page, 0, lab.cell_index("session.start(") - 1)
                kernel = jupyter.kernel()
                try:
                    kernel.run("import time; from hpp_irrt.device_loop import DeviceLoop")
                    kernel.run("loop = DeviceLoop(device, problem.space); loop.start()")
                    baseline = press(page, kernel, args.presses)
                    kernel.run("loop.stop()")
                    n, viewed = args.presses, ", viewer=viewer"
                    process = session_phase(page, kernel, n, "process", viewed)
                    threaded = viewed + ", planner_process=False"
                    thread = session_phase(page, kernel, n, "thread", threaded)
                    blind = session_phase(page, kernel, n, "blind", ", viewer=None")
                finally:
                    kernel.run("import hpp_irrt.viewer; hpp_irrt.viewer.close_server()")
                    kernel.client.stop_channels()
        finally:
            jupyter.close()
    print(f"key-down/up to device sample, {args.presses} presses of W per phase (ms)")
    head = ("phase", "events", "kernel p50", "p95", "sample p50", "p95", "max")
    print("{:10s} {:>6s} {:>10s} {:>6s} {:>10s} {:>6s} {:>6s}".format(*head))
    phases = (("baseline", baseline), ("process", process), ("thread", thread), ("no view", blind))
    for name, s in phases:
        print(
            f"{name:10s} {s['events']:6d} {s['to_kernel_p50_ms']:10.1f} "
            f"{s['to_kernel_p95_ms']:6.1f} {s['to_sample_p50_ms']:10.1f} "
            f"{s['to_sample_p95_ms']:6.1f} {s['to_sample_max_ms']:6.1f}"
        )
    for name, s in phases[1:]:
        ratio = s["to_sample_p95_ms"] / baseline["to_sample_p95_ms"]
        print(f"{name} / baseline, p95 to sample: {ratio:.2f}")
    ends = [s["planning at the end"] for _, s in phases[1:]]
    print("the planner ran until the end of each phase:", ends)


if __name__ == "__main__":
    main()
