// Playback bar: play/pause, scrub, speed 0.25x-4x, frame counter. It owns the clock; the app
// asks it each animation frame which frame to show.
export class Playback {
  constructor({ button, scrub, speed, counter }) {
    Object.assign(this, { button, scrub, speedSel: speed, counter });
    this.frames = 0;
    this.fps = 30;
    this.time = 0;       // seconds into the clip
    this.playing = false;
    this.loop = true;
    this.onEnd = null;   // called when a non-looping clip runs out (steering asks for more)
    button.onclick = () => this.toggle();
    scrub.oninput = () => { this.time = Number(scrub.value) / this.fps; this.#label(); };
  }

  get speed() { return Number(this.speedSel.value); }
  get frame() { return Math.min(this.frames - 1, Math.max(0, Math.floor(this.time * this.fps + 1e-6))); }

  setClip(frames, fps, { keepTime = false, play = true, loop = true } = {}) {
    this.frames = frames;
    this.fps = fps;
    this.loop = loop;
    if (!keepTime) this.time = 0;
    this.scrub.max = String(Math.max(0, frames - 1));
    if (play) this.play();
    this.#label();
  }

  play() { this.playing = true; this.button.textContent = 'Pause'; }
  pause() { this.playing = false; this.button.textContent = 'Play'; }
  toggle() { this.playing ? this.pause() : this.play(); }

  // Advance by dt seconds of wall time; returns the frame to show.
  tick(dt) {
    if (this.playing && this.frames > 1) {
      this.time += dt * this.speed;
      const end = (this.frames - 1) / this.fps;
      if (this.time > end) {
        if (this.loop) this.time %= end;
        else { this.time = end; this.onEnd?.(); }
      }
    }
    const at = String(this.frame);
    if (this.scrub.value !== at) this.scrub.value = at;
    this.#label();
    return this.frame;
  }

  // The DOM is written only when the text changes, and the time shown is the frame's, so it
  // changes at the clip's rate: every write repaints the page, which in software rendering kept
  // the GPU process at 1.7 of 2 cores on a paused page.
  #label() {
    const text = `${this.frames ? this.frame + 1 : 0} / ${this.frames}  ·  ${(this.frames ? this.frame / this.fps : 0).toFixed(2)} s`;
    if (text !== this.counter.textContent) this.counter.textContent = text;
  }
}
