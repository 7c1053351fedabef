// Drives hpp_irrt/devices/joystick.js with a minimal fake DOM and a fake anywidget model;
// prints what the model received, as JSON (see test_joystick_js.py).
import { readFileSync } from "node:fs";

class El {
  constructor(tag) {
    this.tag = tag;
    this.children = [];
    this.listeners = {};
    this.attrs = {};
    this.style = {};
    this.className = "";
    this.textContent = "";
    this.tabIndex = -1;
    this.classes = new Set();
    this.classList = {
      toggle: (c, on) => (on ? this.classes.add(c) : this.classes.delete(c)),
      add: (c) => this.classes.add(c),
    };
  }
  append(...c) { this.children.push(...c); }
  appendChild(c) { this.children.push(c); }
  setAttribute(k, v) { this.attrs[k] = v; }
  addEventListener(t, f) { (this.listeners[t] ||= []).push(f); }
  removeEventListener(t, f) { this.listeners[t] = (this.listeners[t] || []).filter((g) => g !== f); }
  dispatch(t, ev = {}) {
    const e = { defaultPrevented: false, propagationStopped: false, ...ev };
    e.preventDefault = () => { e.defaultPrevented = true; };
    e.stopPropagation = () => { e.propagationStopped = true; };
    for (const f of this.listeners[t] || []) f(e);
    return e;
  }
  getBoundingClientRect() { return { left: 0, top: 0, width: 160, height: 160 }; }
  setPointerCapture() {}
  focus() { document.activeElement = this; this.dispatch("focus"); }
  blur() { document.activeElement = null; this.dispatch("blur"); }
}

const doc = new El("document");
doc.activeElement = null;
doc.visibilityState = "visible";
doc.createElement = (t) => new El(t);
globalThis.document = doc;
let frames = [];
let now = 0; // ms; the page's clock starts at the epoch ms EPOCH
const EPOCH = 1.7e12;
globalThis.performance = { timeOrigin: EPOCH, now: () => now };
Date.now = () => EPOCH + now;
globalThis.requestAnimationFrame = (f) => { frames.push(f); return frames.length; };
globalThis.cancelAnimationFrame = (id) => { frames[id - 1] = () => {}; };
let intervals = [];
globalThis.setInterval = (f) => { intervals.push(f); return intervals.length; };
globalThis.clearInterval = () => { intervals = []; };
function tick(ms = 16) { now += ms; const fs = frames; frames = []; fs.forEach((f) => f(now)); }

const handlers = {};
const model = {
  data: {
    held: [], pad: [0, 0], beat: 0, beat_ms: 100, stamp: [0, 0], ack: 0,
    warn_after_ms: 1000, instructions: "help",
  },
  sent: [],
  get(k) { return this.data[k]; },
  set(k, v) { this.data[k] = v; },
  save_changes() { this.sent.push(JSON.parse(JSON.stringify(this.data))); },
  on(e, f) { handlers[e] = f; },
  off(e) { delete handlers[e]; },
};
function ack(seq) { model.data.ack = seq; handlers["change:ack"](); }

const src = readFileSync(process.argv[2], "utf8");
const widget = (await import("data:text/javascript," + encodeURIComponent(src))).default;
const el = new El("div");
const cleanup = widget.render({ model, el });
const root = el.children[0];
const pad = root.children[0];
const out = { attrs: root.attrs, tabIndex: root.tabIndex };

root.focus();
now = 5;
const e = root.dispatch("keydown", { code: "KeyW", timeStamp: 3 });
out.prevented = e.defaultPrevented && e.propagationStopped;
out.atOnce = model.sent.slice(); // before any animation frame
root.dispatch("keydown", { code: "KeyW", repeat: true });
root.dispatch("keydown", { code: "KeyD" });
out.afterPress = model.sent.slice();
tick();
out.afterFrame = model.sent.slice(out.afterPress.length);
ack(1);
out.statusAcked = root.children[1].children[1].textContent;
for (let i = 0; i < 10; i++) tick();
out.beatAfter176ms = model.data.beat;
out.firstBeat = model.sent[2];
out.sendsWhileHeld = model.sent.length;
ack(model.data.stamp[0]);
root.dispatch("keyup", { code: "KeyW" });
root.dispatch("keyup", { code: "KeyD" });
tick();
out.afterRelease = model.data.held;
now += 1500; // no ack for 1.5 s: a cell blocks the kernel
intervals.forEach((f) => f());
out.statusBlocked = root.children[1].children[1].textContent;
out.blocked = root.classes.has("blocked");
ack(model.data.stamp[0]);
out.unblocked = !root.classes.has("blocked");
const sendsAtRelease = model.sent.length;
for (let i = 0; i < 20; i++) tick();
out.sendsWhenIdle = model.sent.length - sendsAtRelease;
out.framesWhenIdle = frames.length;
pad.dispatch("pointerdown", { pointerId: 1, clientX: 120, clientY: 40 });
tick();
out.padDown = model.data.pad;
pad.dispatch("pointermove", { pointerId: 1, clientX: 400, clientY: 80 });
pad.dispatch("pointermove", { pointerId: 1, clientX: 500, clientY: 80 });
const before = model.sent.length;
tick();
out.padFar = model.data.pad;
out.sendsForTwoMoves = model.sent.length - before;
pad.dispatch("pointerup", { pointerId: 1 });
tick();
out.padUp = model.data.pad;
// a tap released before the kernel saw it: the release waits for the acknowledgement
root.dispatch("keydown", { code: "KeyR" });
const tap = model.data.stamp[0];
root.dispatch("keyup", { code: "KeyR" });
out.heldBeforeAck = model.data.held;
ack(tap);
out.heldAfterAck = model.data.held;
root.dispatch("keydown", { code: "KeyQ" });
tick();
root.blur();
tick();
out.heldAfterBlur = model.data.held;
root.focus();
root.dispatch("keydown", { code: "KeyE" });
tick();
cleanup();
out.heldAfterCleanup = model.data.held;
console.log(JSON.stringify(out));
