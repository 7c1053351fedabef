// On-screen joystick and keyboard for hpp-irrt (an anywidget ES module).
//
// Model traits (see hpp_irrt/devices/notebook.py, JoystickWidget):
//   held   — codes (KeyboardEvent.code, layout independent) of the keys held, as a set
//            (sorted list); not named `keys`, which clashes with Backbone's keys()
//   pad    — [x, y] in the unit disc, the pad's deflection (y up)
//   beat   — a counter incremented every `beat_ms` while anything is held, so that the
//            kernel can tell a held key from a lost key-up or a closed tab (stale timeout)
// Events are coalesced and sent at most once per animation frame.

const CSS_CLASS = "hpp-irrt-joystick";

function render({ model, el }) {
  const root = document.createElement("div");
  root.className = CSS_CLASS;
  root.tabIndex = 0; // focusable: receives key events
  // JupyterLab (Lumino 2) and older frontends: keys typed here are not notebook shortcuts
  root.setAttribute("data-lm-suppress-shortcuts", "true");
  root.setAttribute("data-p-suppress-shortcuts", "true");
  const pad = document.createElement("div");
  pad.className = "hpp-irrt-pad";
  const knob = document.createElement("div");
  knob.className = "hpp-irrt-knob";
  pad.appendChild(knob);
  const side = document.createElement("div");
  side.className = "hpp-irrt-side";
  const help = document.createElement("div");
  help.className = "hpp-irrt-help";
  help.textContent = model.get("instructions");
  const status = document.createElement("div");
  status.className = "hpp-irrt-status";
  side.append(help, status);
  root.append(pad, side);
  el.appendChild(root);

  const held = new Set();
  let xy = [0, 0];
  let dragging = false;
  let dirty = false;
  let frame = 0;
  let lastBeat = -Infinity;

  function showStatus() {
    const focused = document.activeElement === root;
    const keys = held.size ? Array.from(held).join(" ") : "—";
    status.textContent =
      (focused ? "listening" : "click to control") +
      ` · keys: ${keys} · pad: ${xy[0].toFixed(2)}, ${xy[1].toFixed(2)}`;
    root.classList.toggle("focused", focused);
  }

  function schedule() {
    if (!frame) frame = requestAnimationFrame(flush);
  }

  function flush(now) {
    frame = 0;
    let changed = false;
    if (dirty) {
      model.set("held", Array.from(held).sort());
      model.set("pad", [xy[0], xy[1]]);
      dirty = false;
      changed = true;
    }
    const active = held.size > 0 || dragging;
    if (active && now - lastBeat >= model.get("beat_ms")) {
      model.set("beat", model.get("beat") + 1);
      lastBeat = now;
      changed = true;
    }
    if (changed) model.save_changes();
    if (active) schedule(); // keep the heartbeat going while something is held
    showStatus();
  }

  function onKeyDown(event) {
    if (event.code === "Tab") return; // leave the widget
    if (event.code === "Escape") {
      root.blur();
      return;
    }
    event.preventDefault(); // no scrolling with arrows or space
    event.stopPropagation(); // no notebook shortcuts
    if (!held.has(event.code)) {
      held.add(event.code);
      dirty = true;
      schedule();
    }
  }

  function onKeyUp(event) {
    event.preventDefault();
    event.stopPropagation();
    if (held.delete(event.code)) {
      dirty = true;
      schedule();
    }
  }

  function releaseKeys() {
    if (held.size) {
      held.clear();
      dirty = true;
    }
    schedule();
  }

  function setPad(x, y) {
    const n = Math.hypot(x, y);
    if (n > 1) {
      x /= n;
      y /= n;
    }
    xy = [x, y];
    const r = pad.getBoundingClientRect();
    knob.style.transform = `translate(${(x * r.width) / 2}px, ${(-y * r.height) / 2}px)`;
    dirty = true;
    schedule();
  }

  function padPoint(event) {
    const r = pad.getBoundingClientRect();
    setPad((2 * (event.clientX - r.left)) / r.width - 1, 1 - (2 * (event.clientY - r.top)) / r.height);
  }

  function onPointerDown(event) {
    dragging = true;
    pad.setPointerCapture(event.pointerId);
    root.focus();
    padPoint(event);
    event.preventDefault();
  }

  function onPointerMove(event) {
    if (dragging) padPoint(event);
  }

  function onPointerUp() {
    if (!dragging) return;
    dragging = false;
    setPad(0, 0);
  }

  function onVisibility() {
    if (document.visibilityState === "hidden") {
      releaseKeys();
      onPointerUp();
    }
  }

  root.addEventListener("keydown", onKeyDown);
  root.addEventListener("keyup", onKeyUp);
  root.addEventListener("blur", releaseKeys); // a key-up elsewhere would be lost
  root.addEventListener("focus", showStatus);
  pad.addEventListener("pointerdown", onPointerDown);
  pad.addEventListener("pointermove", onPointerMove);
  pad.addEventListener("pointerup", onPointerUp);
  pad.addEventListener("pointercancel", onPointerUp);
  pad.addEventListener("lostpointercapture", onPointerUp);
  document.addEventListener("visibilitychange", onVisibility);
  const onInstructions = () => {
    help.textContent = model.get("instructions");
  };
  model.on("change:instructions", onInstructions);
  showStatus();

  return () => {
    if (frame) cancelAnimationFrame(frame);
    document.removeEventListener("visibilitychange", onVisibility);
    model.off("change:instructions", onInstructions);
    if (held.size || xy[0] || xy[1]) {
      model.set("held", []);
      model.set("pad", [0, 0]);
      model.save_changes();
    }
  };
}

export default { render };
