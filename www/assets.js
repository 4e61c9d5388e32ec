// What a worker needs to build the page's walks: the models, recorded walks and SRL nets the
// page was given (a worker has its own wasm instance, so each registers them again).

/** The page's models, walks and SRL nets, as a message field: `{models, walks, srl}`. */
export const assets = (st) => ({ models: [...st.modelBytes], walks: [...st.walkTexts], srl: [...st.srlBytes] });

/** In a worker: registers the `{models, walks, srl}` the page sent with `rdw`. */
export function register(rdw, { models, walks, srl }) {
  for (const [name, bytes] of models || []) rdw.addModel(name, bytes);
  for (const [name, text] of walks || []) rdw.addWalk(name, text);
  for (const [i, bytes] of srl || []) rdw.addSrlNet(i, bytes);
}

/** The five SRL nets' files (Strauss et al. 2020, OpenRDW's), in `rdw_policy::srl::SIZES` order. */
export const SRL_FILES = [10, 20, 30, 40, 50].map((m) => `models/srl/SRLNet_${m}.onnx`);
