"""The widget's JavaScript, run by node against a fake DOM (skipped without node)."""

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from hpp_irrt.devices.notebook_device import JOYSTICK_JS

NODE = shutil.which("node")
HARNESS = Path(__file__).with_name("joystick_harness.mjs")


@pytest.fixture(scope="module")
def run():
    if NODE is None:
        pytest.skip("node is not installed")
    out = subprocess.run(
        [NODE, str(HARNESS), str(JOYSTICK_JS)], capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_focusable_and_suppresses_notebook_shortcuts(run):
    assert run["tabIndex"] == 0
    assert run["attrs"]["data-lm-suppress-shortcuts"] == "true"
    assert run["prevented"]


def test_keys_are_sent_as_a_set_once_per_frame(run):
    (first,) = run["afterPress"]  # two keydowns and a key repeat: one message
    assert first["held"] == ["KeyD", "KeyW"] and first["beat"] == 1
    assert run["afterRelease"] == []


def test_heartbeat_only_while_held(run):
    assert run["beatAfter176ms"] == 2  # every 100 ms, not every frame
    assert run["sendsWhileHeld"] == 2
    assert run["sendsWhenIdle"] == 0 and run["framesWhenIdle"] == 0


def test_pad_is_clipped_to_the_unit_disc_and_recentred(run):
    assert run["padDown"] == [0.5, 0.5]
    assert run["padFar"] == [1, 0]
    assert run["sendsForTwoMoves"] == 1  # moves coalesced per animation frame
    assert run["padUp"] == [0, 0]


def test_blur_and_cleanup_release_the_keys(run):
    assert run["heldAfterBlur"] == []
    assert run["heldAfterCleanup"] == []
