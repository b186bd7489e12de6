// The native CLI's own timings for a graph build plus a default training run (exp 1, seed 1), as
// the WASM benches compare them: the build's stage times without file loading (its "time:" line)
// and train's reported training time; no process start or file writing counted.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

// files: the motion files (none: the built-in walker). -> {build, train} in seconds
export function nativeBuildAndTrain(cli, files = []) {
  const dir = mkdtempSync(join(tmpdir(), 'mograph-native-'));
  try {
    const graph = join(dir, 'g.bin');
    const built = execFileSync(cli, ['graph', 'build', ...(files.length ? files : ['--walker']), '-o', graph], { encoding: 'utf8' });
    // "time: resample 0.00 s, points 0.00 s, grid 0.04 s, edges 0.00 s, scc 0.00 s, load 0.00 s"
    const stages = [...built.match(/^time: (.*)$/m)[1].matchAll(/(\w+) ([0-9.]+) s/g)];
    const build = stages.filter(([, n]) => n !== 'load').reduce((a, [, , t]) => a + Number(t), 0);
    const out = execFileSync(cli, ['train', graph, '--preset', 'exp1', '--seed', '1', '-q', '-o', join(dir, 'p.json')], { encoding: 'utf8' });
    return { build, train: Number(out.match(/ in ([0-9.]+) s:/)[1]) };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
