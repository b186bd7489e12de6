// Readable messages on the page: every error ends here, and the app keeps working.
export class Messages {
  constructor(el) { this.el = el; this.count = 0; this.last = ''; }

  show(text, kind = 'error', seconds = kind === 'error' ? 30 : 6) {
    const div = document.createElement('div');
    div.className = `message ${kind}`;
    div.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    const span = document.createElement('span');
    span.textContent = text;
    const close = document.createElement('button');
    close.type = 'button';
    close.textContent = '×';
    close.title = 'dismiss';
    close.onclick = () => div.remove();
    div.append(span, close);
    this.el.append(div);
    while (this.el.children.length > 4) this.el.firstChild.remove();
    if (seconds > 0) setTimeout(() => div.remove(), seconds * 1000);
    if (kind === 'error') { this.count++; this.last = text; }
  }

  error(e) { this.show(String(e?.message ?? e), 'error'); }
  info(text) { this.show(text, 'info'); }
}
