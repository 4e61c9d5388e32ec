//! Writes the part a model was trained for into an ONNX file's own metadata
//! (`rdw.component`), as the trainer now does, for models exported before it did:
//! `cargo run --release -p rdw-policy --example stamp_part -- FILE.onnx curvature|translation|reset|joint --overwrite`.
//! The file is rewritten in place (through a temporary file and a rename), so `--overwrite`
//! must be given. Only `metadata_props` changes: the graph, and so every action, stays the same.

use prost::Message;
use rdw_policy::onnx::METADATA_COMPONENT;
use tract_onnx::pb;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [file, part, flag] = args.as_slice() else {
        eprintln!("usage: stamp_part FILE.onnx curvature|translation|reset|joint --overwrite");
        return std::process::ExitCode::from(2);
    };
    if flag != "--overwrite" {
        eprintln!("overwrite: {file} is rewritten in place; pass --overwrite");
        return std::process::ExitCode::from(2);
    }
    if !["curvature", "translation", "reset", "joint"].contains(&part.as_str()) {
        eprintln!("part: '{part}' is not curvature, translation, reset or joint");
        return std::process::ExitCode::from(2);
    }
    let result = (|| -> Result<(), String> {
        let bytes = std::fs::read(file).map_err(|e| format!("{file}: {e}"))?;
        let mut m = pb::ModelProto::decode(&bytes[..]).map_err(|e| format!("{file}: {e}"))?;
        m.metadata_props.retain(|p| p.key != METADATA_COMPONENT);
        m.metadata_props.push(pb::StringStringEntryProto {
            key: METADATA_COMPONENT.into(),
            value: part.clone(),
        });
        rdw_io::write_atomic(std::path::Path::new(file), &m.encode_to_vec())
            .map_err(|e| e.to_string())
    })();
    match result {
        Ok(()) => {
            println!("{file}: part {part}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
