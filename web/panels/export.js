// Export glTF: the last replay as an animated, skinned GLB, written in the worker by the WASM core
// with the writer `mograph export-gltf` uses (core/gltf_write.hpp), so Blender, three.js and game
// engines play what the page showed. A build without the glTF writer says so in the message.
export function attachGltfExport({ button, worker, job, messages, status }) {
  button.onclick = () => job('export', async () => {
    const glb = await worker.call('exportGlb', { body: true });
    status.exportGlb = { bytes: glb.byteLength };
    const a = document.createElement('a');
    a.href = URL.createObjectURL(new Blob([glb], { type: 'model/gltf-binary' }));
    a.download = 'mograph-rollout.glb';
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
    messages.info(`exported the replay as glTF (GLB, ${(glb.byteLength / 1024).toFixed(0)} KiB, skinned capsule body)`);
  });
}
