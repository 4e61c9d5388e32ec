// What a worker needs to build the page's walks: the models and recorded walks the page was
// given (a worker has its own wasm instance, so each registers them again).

/** The page's models and walks, as a message field: `{models, walks}`. */
export const assets = (st) => ({ models: [...st.modelBytes], walks: [...st.walkTexts] });

/** In a worker: registers the `{models, walks}` the page sent with `rdw`. */
export function register(rdw, { models, walks }) {
  for (const [name, bytes] of models || []) rdw.addModel(name, bytes);
  for (const [name, text] of walks || []) rdw.addWalk(name, text);
}
