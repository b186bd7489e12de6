// Starts mograph-server on a free port (--port 0) and resolves with the URL it prints; the
// process (`proc`) is the caller's to kill. Shared by the tests that talk to a real server.
import { spawn } from 'node:child_process';

export function startServer(binary, args) {
  const proc = spawn(binary, ['--port', '0', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  proc.stderr.on('data', (d) => { stderr += d; });
  return new Promise((ok, fail) => {
    let out = '';
    const timer = setTimeout(() => fail(new Error(`mograph-server did not start: ${stderr}`)), 20000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/serving on (http:\/\/[^\s]+)/);
      if (m) { clearTimeout(timer); ok({ proc, url: m[1].replace(/\/$/, '') }); }
    });
    proc.on('exit', (code) => { clearTimeout(timer); fail(new Error(`mograph-server exited (${code}): ${stderr}`)); });
  });
}
