// Data panel: the built-in walker, uploads (file picker and drag and drop) of BVH, ASF + AMC or
// C3D, and the graph parameters.
const ORDER = { asf: 0, amc: 1 };  // an ASF must come before the AMC files it applies to

export function sortForLoading(files) {
  const ext = (f) => f.name.toLowerCase().split('.').pop();
  return [...files].sort((a, b) => (ORDER[ext(a)] ?? 2) - (ORDER[ext(b)] ?? 2) || a.name.localeCompare(b.name));
}

export class DataPanel {
  constructor({ dropZone, input, walkerButton, list, onFiles, onWalker, onSelect }) {
    this.list = list;
    walkerButton.onclick = () => onWalker();
    input.onchange = () => { if (input.files.length) onFiles([...input.files]); input.value = ''; };
    const stop = (e) => { e.preventDefault(); e.stopPropagation(); };
    for (const t of [dropZone, document.body]) {
      t.addEventListener('dragover', (e) => { stop(e); dropZone.classList.add('over'); });
      t.addEventListener('dragleave', (e) => { stop(e); dropZone.classList.remove('over'); });
      t.addEventListener('drop', (e) => {
        stop(e);
        dropZone.classList.remove('over');
        if (e.dataTransfer?.files?.length) onFiles([...e.dataTransfer.files]);
      });
    }
    this.onSelect = onSelect;
  }

  showMotions(motions) {
    this.list.replaceChildren();
    motions.forEach((m, i) => {
      const li = document.createElement('li');
      const b = document.createElement('button');  // a button: reachable and pressable by keyboard
      b.type = 'button';
      b.className = 'link';
      b.textContent = `${m.name} · ${m.format} · ${m.frames} frames @ ${Number(m.fps).toFixed(0)} fps · ${m.joints} joints` +
        (m.keyFrames ? ` (file: ${m.keyFrames} frames @ ${m.keyRate} fps)` : '');
      b.title = 'view this clip';
      b.onclick = () => this.onSelect?.(i);
      li.append(b);
      this.list.append(li);
    });
  }
}

// Graph params in the core's dialect (params_json.hpp), the same for the worker and the server.
export function readParams() {
  const num = (id) => Number(document.getElementById(id).value);
  return { window_seconds: num('p-window'), ratio: num('p-ratio'), threshold: num('p-threshold'),
    blend_seconds: num('p-blend'), fps: num('p-fps') };
}

// Load options of the one JSON dialect (params_json.hpp): how BVH position channels combine with
// OFFSET (bvh.hpp) and the joint that carries the body's translation. Only the ones given, so a
// request without them keeps its id. The browser applies them when files load, the server when
// it builds a graph.
export function readLoadOptions() {
  const o = {};
  const positions = document.getElementById('l-bvh-positions').value;
  if (positions !== 'auto') o.bvh_positions = positions;
  const root = document.getElementById('l-root-joint').value.trim();
  if (root) o.root_joint = root;
  return o;
}
