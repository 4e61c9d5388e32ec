// @ts-check
// The training's keeping in IndexedDB (the page and the training worker both use it): the run
// in progress (its checkpoint text, the trainer's own, and the page's budget) so a reload
// resumes it, and the policies trained in this browser (ONNX bytes and card) so they stay in
// the menus. One database, two stores; every call resolves or rejects, none throws.

const DB = 'rdw-train', VERSION = 1;
export const RUN = 'run', MODELS = 'models';

function open() {
  return new Promise((ok, fail) => {
    if (typeof indexedDB === 'undefined') { fail(new Error('IndexedDB is not available here')); return; }
    const r = indexedDB.open(DB, VERSION);
    r.onupgradeneeded = () => {
      for (const s of [RUN, MODELS]) if (!r.result.objectStoreNames.contains(s)) r.result.createObjectStore(s);
    };
    r.onsuccess = () => ok(r.result);
    r.onerror = () => fail(r.error || new Error('IndexedDB: the database did not open'));
    r.onblocked = () => fail(new Error('IndexedDB: the database is blocked by another tab'));
  });
}

/** Runs `f(store)` in a transaction of `store` (`mode`: 'readonly' or 'readwrite'); resolves
 * to the request's result once the transaction completed. */
async function tx(store, mode, f) {
  const db = await open();
  try {
    return await new Promise((ok, fail) => {
      const t = db.transaction(store, mode);
      const req = f(t.objectStore(store));
      t.oncomplete = () => ok(req ? req.result : undefined);
      t.onerror = () => fail(t.error || new Error('IndexedDB: the transaction failed'));
      t.onabort = () => fail(t.error || new Error('IndexedDB: the transaction was aborted (storage full?)'));
    });
  } finally { db.close(); }
}

export const put = (store, key, value) => tx(store, 'readwrite', (s) => s.put(value, key));
export const get = (store, key) => tx(store, 'readonly', (s) => s.get(key));
export const del = (store, key) => tx(store, 'readwrite', (s) => s.delete(key));
/** Every `[key, value]` of `store`. */
export async function entries(store) {
  const [keys, values] = await Promise.all([tx(store, 'readonly', (s) => s.getAllKeys()), tx(store, 'readonly', (s) => s.getAll())]);
  return keys.map((k, i) => [k, values[i]]);
}
