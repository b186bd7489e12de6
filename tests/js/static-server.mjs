// A tiny static file server for the browser tests (and for trying the page by hand):
//   node tests/js/static-server.mjs [ROOT=web] [PORT=0]   -> prints "serving on PORT"
// Same headers as the native server: COOP/COEP (cross-origin isolation), exact MIME types,
// no compression. Only files under ROOT are served; anything else is 404.
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const MIME = {
  '.html': 'text/html; charset=utf-8', '.js': 'application/javascript; charset=utf-8',
  '.mjs': 'application/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8',
  '.json': 'application/json', '.wasm': 'application/wasm', '.png': 'image/png',
  '.svg': 'image/svg+xml', '.bvh': 'text/plain; charset=utf-8', '.txt': 'text/plain; charset=utf-8',
};

// isolated: false leaves out COOP/COEP, as a plain static host would (the page then runs the
// single-threaded module and says so).
export function startStaticServer(root, port = 0, host = '127.0.0.1', { isolated = true } = {}) {
  const base = resolve(root);
  const server = createServer(async (req, res) => {
    const headers = {
      ...(isolated ? { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' } : {}),
      'Cache-Control': 'no-cache',
    };
    try {
      let path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      if (path.endsWith('/')) path += 'index.html';
      const file = resolve(join(base, path));
      if (file !== base && !file.startsWith(base + sep)) throw Object.assign(new Error('outside root'), { code: 'ENOENT' });
      if (!(await stat(file)).isFile()) throw Object.assign(new Error('not a file'), { code: 'ENOENT' });
      const body = await readFile(file);
      res.writeHead(200, { ...headers, 'Content-Type': MIME[extname(file)] ?? 'application/octet-stream', 'Content-Length': body.length });
      res.end(req.method === 'HEAD' ? undefined : body);
    } catch (e) {
      res.writeHead(e.code === 'ENOENT' || e instanceof URIError ? 404 : 500, { ...headers, 'Content-Type': 'text/plain' });
      res.end('not found\n');
    }
  });
  return new Promise((ok, fail) => {
    server.once('error', fail);
    server.listen(port, host, () => ok({ server, port: server.address().port, url: `http://${host}:${server.address().port}/` }));
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const root = process.argv[2] ?? fileURLToPath(new URL('../../web', import.meta.url));
  const { port } = await startStaticServer(root, Number(process.argv[3] ?? 0));
  console.log(`serving on ${port}`);
}
