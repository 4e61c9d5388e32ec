//! Writes a feed-forward Gaussian policy as an ONNX file with the names and constants of
//! Unity ML-Agents 2.x (SPEC section 6), from plain weights, with tract-onnx's protobuf types.
//!
//! The graph, for an input `obs_0` of shape [batch, n]:
//! `x = clip((obs_0 - mean) * inv_std, -clip_obs, clip_obs)` (clip_obs 5 as in ML-Agents), then per hidden layer
//! `x = tanh(x W^T + b)`, then the head `mu = x W^T + b`, and
//! `deterministic_continuous_actions = clip(mu, -1, 1)`. `continuous_actions` is the same
//! tensor (a deterministic export: no noise is sampled inside the graph). Three constant
//! outputs follow ML-Agents: `version_number` = 3, `memory_size` = 0 and
//! `continuous_action_output_shape` = k, each a float32 tensor of shape [1].

use prost::Message;
use tract_onnx::pb;

/// Input name.
pub const INPUT: &str = "obs_0";
/// The deterministic action output.
pub const DETERMINISTIC: &str = "deterministic_continuous_actions";
/// The (here also deterministic) action output.
pub const STOCHASTIC: &str = "continuous_actions";
/// ML-Agents' model export version written in `version_number`.
pub const VERSION_NUMBER: f32 = 3.0;
/// The `metadata_props` key naming the part a model was trained for.
pub const METADATA_COMPONENT: &str = "rdw.component";
/// The `metadata_props` key naming the observation layout (`rdw_core::rl::Observation`;
/// absent: the paper's).
pub const METADATA_OBSERVATION: &str = "rdw.observation";
/// The `metadata_props` key naming how the reset action becomes a heading
/// (`rdw_core::rl::ResetAction`; absent: the paper's turn).
pub const METADATA_RESET_ACTION: &str = "rdw.reset_action";
/// ML-Agents' clip of normalised observations.
pub const CLIP_OBS: f32 = 5.0;

pub use crate::mlp::{Dense, MlpPolicy};

/// Reading and writing the ONNX file of a policy (the network itself, its checks and its
/// forward pass are in `mlp`, so this module uses that one and not the other way round).
impl MlpPolicy {
    /// The policy a file holds if its graph is exactly the one [`MlpPolicy::to_onnx`] writes
    /// for some weights: the weights are read by name, the graph is rebuilt from them and
    /// compared whole (nodes, constants, shapes), so running [`crate::mlp::Mlp`] on them is
    /// running that graph. `None` for any other graph (tract runs those).
    pub fn from_proto(m: &pb::ModelProto) -> Option<MlpPolicy> {
        let g = m.graph.as_ref()?;
        let find = |name: &str| g.initializer.iter().find(|t| t.name == name);
        let values = |t: &pb::TensorProto| -> Option<Vec<f32>> {
            (t.data_type == FLOAT && t.raw_data.len().is_multiple_of(4)).then(|| {
                t.raw_data
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect()
            })
        };
        let dense = |name: &str| -> Option<Dense> {
            let w = find(&format!("{name}.weight"))?;
            let [o, i] = w.dims[..] else { return None };
            let (outputs, inputs) = (usize::try_from(o).ok()?, usize::try_from(i).ok()?);
            let (w, b) = (values(w)?, values(find(&format!("{name}.bias"))?)?);
            (inputs.checked_mul(outputs)? == w.len() && b.len() == outputs).then_some(Dense {
                inputs,
                outputs,
                w,
                b,
            })
        };
        let mut hidden = Vec::new();
        while let Some(l) = dense(&format!("hidden{}", hidden.len())) {
            hidden.push(l);
        }
        let obs_mean = values(find("obs_mean")?)?;
        let p = MlpPolicy {
            obs_size: obs_mean.len(),
            obs_mean,
            obs_inv_std: values(find("obs_inv_std")?)?,
            clip_obs: *values(find("obs_clip_hi")?)?.first()?,
            hidden,
            head: dense("mu")?,
        };
        p.check().ok()?;
        // The clip is a clamp's bound: NaN or negative would be no bound at all.
        if p.clip_obs.is_nan() || p.clip_obs <= 0.0 {
            return None;
        }
        (model_proto(&p).graph.as_ref() == Some(g)).then_some(p)
    }

    /// The ONNX file.
    pub fn to_onnx(&self) -> Result<Vec<u8>, String> {
        self.to_onnx_for(None)
    }

    /// The ONNX file, with the part it was trained for (`curvature`, `translation`, `reset`
    /// or `joint`) in its metadata (`METADATA_COMPONENT`), so loaders can refuse it elsewhere.
    pub fn to_onnx_for(&self, component: Option<&str>) -> Result<Vec<u8>, String> {
        let meta: Vec<(&str, &str)> = component
            .map(|c| (METADATA_COMPONENT, c))
            .into_iter()
            .collect();
        self.to_onnx_with(&meta)
    }

    /// The ONNX file with `metadata` (key, value) pairs in its `metadata_props`, in order.
    pub fn to_onnx_with(&self, metadata: &[(&str, &str)]) -> Result<Vec<u8>, String> {
        self.check()?;
        let mut m = model_proto(self);
        for (k, v) in metadata {
            m.metadata_props.push(pb::StringStringEntryProto {
                key: (*k).into(),
                value: (*v).into(),
            });
        }
        Ok(m.encode_to_vec())
    }
}

const FLOAT: i32 = pb::tensor_proto::DataType::Float as i32;

fn tensor(name: &str, dims: &[usize], data: &[f32]) -> pb::TensorProto {
    pb::TensorProto {
        name: name.into(),
        dims: dims.iter().map(|&d| d as i64).collect(),
        data_type: FLOAT,
        raw_data: data.iter().flat_map(|v| v.to_le_bytes()).collect(),
        ..Default::default()
    }
}

fn node(
    op: &str,
    name: &str,
    inputs: &[&str],
    output: &str,
    attribute: Vec<pb::AttributeProto>,
) -> pb::NodeProto {
    pb::NodeProto {
        input: inputs.iter().map(|s| s.to_string()).collect(),
        output: vec![output.into()],
        name: name.into(),
        op_type: op.into(),
        attribute,
        ..Default::default()
    }
}

fn int_attr(name: &str, i: i64) -> pb::AttributeProto {
    pb::AttributeProto {
        name: name.into(),
        r#type: pb::attribute_proto::AttributeType::Int as i32,
        i,
        ..Default::default()
    }
}

fn constant(output: &str, value: f32) -> pb::NodeProto {
    let attr = pb::AttributeProto {
        name: "value".into(),
        r#type: pb::attribute_proto::AttributeType::Tensor as i32,
        t: Some(tensor(output, &[1], &[value])),
        ..Default::default()
    };
    node("Constant", output, &[], output, vec![attr])
}

fn value_info(name: &str, dims: &[Result<usize, &str>]) -> pb::ValueInfoProto {
    use pb::tensor_shape_proto::{Dimension, dimension::Value};
    let dim = dims
        .iter()
        .map(|d| Dimension {
            value: Some(match d {
                Ok(v) => Value::DimValue(*v as i64),
                Err(p) => Value::DimParam(p.to_string()),
            }),
            ..Default::default()
        })
        .collect();
    pb::ValueInfoProto {
        name: name.into(),
        r#type: Some(pb::TypeProto {
            value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor {
                elem_type: FLOAT,
                shape: Some(pb::TensorShapeProto { dim }),
            })),
            ..Default::default()
        }),
        ..Default::default()
    }
}

fn model_proto(p: &MlpPolicy) -> pb::ModelProto {
    let n = p.obs_size;
    let k = p.actions();
    let mut init = vec![
        tensor("obs_mean", &[n], &p.obs_mean),
        tensor("obs_inv_std", &[n], &p.obs_inv_std),
        tensor("obs_clip_lo", &[], &[-p.clip_obs]),
        tensor("obs_clip_hi", &[], &[p.clip_obs]),
        tensor("action_lo", &[], &[-1.0]),
        tensor("action_hi", &[], &[1.0]),
    ];
    let mut nodes = vec![
        node(
            "Sub",
            "normalise_sub",
            &[INPUT, "obs_mean"],
            "obs_centred",
            vec![],
        ),
        node(
            "Mul",
            "normalise_mul",
            &["obs_centred", "obs_inv_std"],
            "obs_scaled",
            vec![],
        ),
        node(
            "Clip",
            "normalise_clip",
            &["obs_scaled", "obs_clip_lo", "obs_clip_hi"],
            "x0",
            vec![],
        ),
    ];
    let mut x = "x0".to_string();
    for (i, l) in p.hidden.iter().enumerate() {
        let (w, b, h, y) = (
            format!("hidden{i}.weight"),
            format!("hidden{i}.bias"),
            format!("h{i}"),
            format!("x{}", i + 1),
        );
        init.push(tensor(&w, &[l.outputs, l.inputs], &l.w));
        init.push(tensor(&b, &[l.outputs], &l.b));
        nodes.push(node(
            "Gemm",
            &format!("hidden{i}"),
            &[&x, &w, &b],
            &h,
            vec![int_attr("transB", 1)],
        ));
        nodes.push(node("Tanh", &format!("hidden{i}_tanh"), &[&h], &y, vec![]));
        x = y;
    }
    init.push(tensor("mu.weight", &[k, p.head.inputs], &p.head.w));
    init.push(tensor("mu.bias", &[k], &p.head.b));
    nodes.push(node(
        "Gemm",
        "mu",
        &[&x, "mu.weight", "mu.bias"],
        "mu_out",
        vec![int_attr("transB", 1)],
    ));
    nodes.push(node(
        "Clip",
        "action_clip",
        &["mu_out", "action_lo", "action_hi"],
        DETERMINISTIC,
        vec![],
    ));
    nodes.push(node(
        "Identity",
        "continuous_actions_identity",
        &[DETERMINISTIC],
        STOCHASTIC,
        vec![],
    ));
    nodes.push(constant("version_number", VERSION_NUMBER));
    nodes.push(constant("memory_size", 0.0));
    nodes.push(constant("continuous_action_output_shape", k as f32));

    let graph = pb::GraphProto {
        node: nodes,
        name: "rdw_policy".into(),
        initializer: init,
        input: vec![value_info(INPUT, &[Err("batch"), Ok(n)])],
        output: vec![
            value_info("version_number", &[Ok(1)]),
            value_info("memory_size", &[Ok(1)]),
            value_info(STOCHASTIC, &[Err("batch"), Ok(k)]),
            value_info("continuous_action_output_shape", &[Ok(1)]),
            value_info(DETERMINISTIC, &[Err("batch"), Ok(k)]),
        ],
        ..Default::default()
    };
    pb::ModelProto {
        ir_version: 7,
        opset_import: vec![pb::OperatorSetIdProto {
            domain: String::new(),
            version: 13,
        }],
        producer_name: "rdw-playground".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        graph: Some(graph),
        ..Default::default()
    }
}
