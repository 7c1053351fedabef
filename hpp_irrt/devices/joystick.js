// On-screen joystick and keyboard for hpp-irrt (an anywidget ES module).
//
// Model traits (see hpp_irrt/devices/notebook_device.py, JoystickWidget):
//   held   — codes (KeyboardEvent.code, layout independent) of the keys held, as a set
//            (sorted list); not named `keys`, which clashes with Backbone's keys()
//   pad    — [x, y] in the unit disc, the pad's deflection (y up)
//   beat   — a counter incremented every `beat_ms` while anything is held, so that the
//            kernel can tell a held key from a lost key-up or a closed tab (stale timeout)
//   stamp  — [sequence number, 1 input / 0 heartbeat, epoch ms of every input event not
//            acknowledged yet...], sent with every message
//   ack    — set by the kernel to the last sequence number it received: the widget shows
//            the round trip, and warns when a message stays unacknowledged `warn_after_ms`
//            (a cell blocking the kernel: its widget messages wait until the cell ends)
// Key changes are sent at once; pad moves are coalesced, at most one per animation frame.
// While a message is on its way, the widget framework merges the next changes into one
// message: a key pressed and released meanwhile would never reach the kernel. So a key-up
// waits until the kernel acknowledged the key-down (the key counts as held one round trip
// at least), and the stamp lists every input event not acknowledged yet, so that the
// kernel logs the delay of each, merged or not.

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
  let eventTime = 0; // epoch ms of the first input event not sent yet
  let frame = 0;
  let lastBeat = -Infinity;
  let seq = Math.max(0, ...(model.get("stamp") || [0]).slice(0, 1));
  const unacked = new Map(); // sequence number -> epoch ms when sent
  const inputs = []; // [sequence number, epoch ms of the event] of unacknowledged inputs
  const pressed = new Map(); // key code -> sequence number of its key-down, until acknowledged
  const releaseDue = new Set(); // keys released before their key-down was acknowledged
  let roundTrip = null;

  const epoch = (event) =>
    performance.timeOrigin +
    (event && Number.isFinite(event.timeStamp) ? event.timeStamp : performance.now());

  function pending() {
    // ms the oldest unacknowledged message has waited (0 if none)
    let oldest = Infinity;
    for (const sent of unacked.values()) oldest = Math.min(oldest, sent);
    return oldest === Infinity ? 0 : Date.now() - oldest;
  }

  function showStatus() {
    const focused = document.activeElement === root;
    const keys = held.size ? Array.from(held).join(" ") : "—";
    const waited = pending();
    const blocked = waited > model.get("warn_after_ms");
    const link = blocked
      ? ` · ⚠ not reaching Python for ${(waited / 1000).toFixed(1)} s: a cell is running ` +
        "(start sessions with session.start(...), which returns)"
      : roundTrip === null
        ? ""
        : ` · Python ✓ ${Math.round(roundTrip)} ms`;
    status.textContent =
      (focused ? "listening" : "click to control") +
      ` · keys: ${keys} · pad: ${xy[0].toFixed(2)}, ${xy[1].toFixed(2)}` +
      link;
    root.classList.toggle("focused", focused);
    root.classList.toggle("blocked", blocked);
  }

  function schedule() {
    if (!frame) frame = requestAnimationFrame(() => flush(performance.now()));
  }

  function send(kind, time) {
    seq += 1;
    if (kind) inputs.push([seq, time]);
    model.set("stamp", [seq, kind, ...inputs.map((input) => input[1])]);
    model.save_changes();
    unacked.set(seq, Date.now());
  }

  function flush(now) {
    frame = 0;
    if (dirty) {
      model.set("held", Array.from(held).sort());
      model.set("pad", [xy[0], xy[1]]);
      dirty = false;
      send(1, eventTime);
      eventTime = 0;
      lastBeat = now; // a message renews the command: the next heartbeat is due beat_ms later
    }
    const active = held.size > 0 || dragging;
    if (active && now - lastBeat >= model.get("beat_ms")) {
      model.set("beat", model.get("beat") + 1);
      lastBeat = now;
      send(0, Date.now());
    }
    if (active) schedule(); // keep the heartbeat going while something is held
    showStatus();
  }

  function changed(event, atOnce) {
    // an input change: keys are sent at once, pad moves once per animation frame
    if (!eventTime) eventTime = epoch(event);
    dirty = true;
    if (atOnce) {
      if (frame) cancelAnimationFrame(frame);
      flush(performance.now());
    } else {
      schedule();
    }
  }

  function onAck() {
    const ack = model.get("ack");
    for (const [s, sent] of unacked) {
      if (s > ack) continue;
      if (s === ack) roundTrip = Date.now() - sent;
      unacked.delete(s);
    }
    while (inputs.length && inputs[0][0] <= ack) inputs.shift();
    let released = false;
    for (const [code, s] of pressed) {
      if (s > ack) continue;
      pressed.delete(code); // the kernel saw it held
      if (releaseDue.delete(code)) released = held.delete(code) || released;
    }
    if (released) changed(null, true);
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
    releaseDue.delete(event.code); // pressed again before its delayed release
    if (!held.has(event.code)) {
      held.add(event.code);
      changed(event, true);
      pressed.set(event.code, seq);
    }
  }

  function onKeyUp(event) {
    event.preventDefault();
    event.stopPropagation();
    if (!held.has(event.code)) return;
    if (pressed.has(event.code)) {
      releaseDue.add(event.code); // released once the kernel has seen the key-down
      return;
    }
    held.delete(event.code);
    changed(event, true);
  }

  function releaseKeys() {
    // leaving the widget (blur, hidden tab): every key up at once, acknowledged or not
    pressed.clear();
    releaseDue.clear();
    if (held.size) {
      held.clear();
      changed(null, true);
    }
    schedule();
  }

  function setPad(x, y, event) {
    const n = Math.hypot(x, y);
    if (n > 1) {
      x /= n;
      y /= n;
    }
    xy = [x, y];
    const r = pad.getBoundingClientRect();
    knob.style.transform = `translate(${(x * r.width) / 2}px, ${(-y * r.height) / 2}px)`;
    changed(event, false);
  }

  function padPoint(event) {
    const r = pad.getBoundingClientRect();
    setPad(
      (2 * (event.clientX - r.left)) / r.width - 1,
      1 - (2 * (event.clientY - r.top)) / r.height,
      event,
    );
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

  function onPointerUp(event) {
    if (!dragging) return;
    dragging = false;
    setPad(0, 0, event);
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
  model.on("change:ack", onAck);
  const watch = setInterval(showStatus, 250); // the warning appears even with no new input
  showStatus();

  return () => {
    if (frame) cancelAnimationFrame(frame);
    clearInterval(watch);
    document.removeEventListener("visibilitychange", onVisibility);
    model.off("change:instructions", onInstructions);
    model.off("change:ack", onAck);
    if (held.size || xy[0] || xy[1]) {
      model.set("held", []);
      model.set("pad", [0, 0]);
      model.save_changes();
    }
  };
}

export default { render };
