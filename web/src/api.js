// The coveritd HTTP API (docs/daemon.md, docs/web.md): every call sends the token.

const TOKEN_KEY = 'coverit.token';

export function token() {
  const m = /(?:^|[#&])token=([0-9a-fA-F]+)/.exec(location.hash);
  if (m) {
    localStorage.setItem(TOKEN_KEY, m[1]);
    history.replaceState(null, '', location.pathname + location.search);
  }
  return localStorage.getItem(TOKEN_KEY) || '';
}

export function setToken(t) { localStorage.setItem(TOKEN_KEY, t.trim()); }

export class ApiError extends Error {
  constructor(status, body) {
    super(body?.error?.message || `HTTP ${status}`);
    this.status = status;
    this.code = body?.error?.code;
    this.body = body;
  }
}

export async function api(method, path, body) {
  const res = await fetch('/api/v1/' + path, {
    method,
    headers: { Authorization: 'Bearer ' + token(), ...(body !== undefined ? { 'Content-Type': 'application/json' } : {}) },
    body: body !== undefined ? JSON.stringify(body) : undefined,
  });
  const text = await res.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { json = null; }
  if (!res.ok) throw new ApiError(res.status, json);
  return json;
}

export const get = (p) => api('GET', p);
export const post = (p, b = {}) => api('POST', p, b);

/// Downloads a file the API serves (the token cannot go into a plain link).
export async function download(path, name) {
  const res = await fetch('/api/v1/' + path, { headers: { Authorization: 'Bearer ' + token() } });
  if (!res.ok) throw new ApiError(res.status, await res.json().catch(() => null));
  const url = URL.createObjectURL(await res.blob());
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 5000);
}

export async function fetchBytes(path) {
  const res = await fetch('/api/v1/' + path, { headers: { Authorization: 'Bearer ' + token() } });
  if (!res.ok) throw new ApiError(res.status, await res.json().catch(() => null));
  return res.arrayBuffer();
}

/// Follows the event stream (Server-Sent Events over fetch, so the token goes in a
/// header); reconnects from the last event id. Returns a stop function.
export function followEvents(onEvent) {
  let stopped = false;
  let since = null;
  let controller = null;
  (async () => {
    while (!stopped) {
      controller = new AbortController();
      try {
        const q = since === null ? '' : `?since=${since}`;
        const res = await fetch('/api/v1/events' + q, { headers: { Authorization: 'Bearer ' + token() }, signal: controller.signal });
        if (!res.ok) throw new Error('events ' + res.status);
        const reader = res.body.getReader();
        const dec = new TextDecoder();
        let buf = '';
        for (;;) {
          const { value, done } = await reader.read();
          if (done) break;
          buf += dec.decode(value, { stream: true });
          let i;
          while ((i = buf.indexOf('\n\n')) >= 0) {
            const block = buf.slice(0, i);
            buf = buf.slice(i + 2);
            const ev = { id: null, type: 'message', data: '' };
            for (const line of block.split('\n')) {
              if (line.startsWith('id: ')) ev.id = Number(line.slice(4));
              else if (line.startsWith('event: ')) ev.type = line.slice(7);
              else if (line.startsWith('data: ')) ev.data += line.slice(6);
            }
            if (ev.id !== null) since = ev.id;
            if (ev.data) {
              try { onEvent(ev.type, JSON.parse(ev.data)); } catch (e) { console.warn(e); }
            }
          }
        }
      } catch (e) {
        if (stopped) return;
      }
      if (!stopped) await new Promise((r) => setTimeout(r, 1000));
    }
  })();
  return () => { stopped = true; controller?.abort(); };
}
