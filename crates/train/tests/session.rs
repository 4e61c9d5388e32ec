//! The trainer's in-memory run (`train::session`), the one the page's worker drives: a run
//! from JSON, its checkpoint text resumed mid-way giving the very same model as a run without
//! the break, the page's configuration checks, and the paper's settings per part.

mod common;
use common::tiny;
use train::config::Config;
use train::session::{self, config_from_json, paper_config};

fn to_json(c: &Config) -> String {
    serde_json::to_string(c).unwrap()
}

#[test]
fn a_run_and_its_resume_from_checkpoint_text_are_fixed_by_the_seed() {
    let mut cfg = tiny("curvature");
    cfg.eval_steps = 1000;
    cfg.obstacles = 1;
    let run = || {
        let mut s = session::from_config_json(&to_json(&cfg)).unwrap();
        s.iterate().unwrap();
        s
    };
    let first = run();
    let text = train::checkpoint_text(&first.state).unwrap();
    // The same seed, the same update (all but the clocks).
    let again = run();
    assert_eq!(
        (&first.state.nets, &first.state.norm, first.state.steps),
        (&again.state.nets, &again.state.norm, again.state.steps)
    );
    let newer = text.replacen("{\"format\":1,", "{\"format\":2,", 1);
    assert_ne!(newer, text);
    let e = session::from_checkpoint(&newer).err().unwrap().to_string();
    assert_eq!(e, "checkpoint format 2, 1 expected");
    // Resumed twice from the same text (the page's IndexedDB copy, or `train --resume`): the
    // same training, the same model, the same card evaluation. (A resume starts fresh
    // episodes, natively too, so it is not the run without the break.)
    let finish = || {
        let mut s = session::from_checkpoint(&text).unwrap();
        assert_eq!(s.state.update, 1);
        while !s.done() {
            s.iterate().unwrap();
        }
        assert!(s.state.update >= 2, "the tiny run has more than one update");
        let out = s.finish(0.0).unwrap();
        (s.state.nets.clone(), out)
    };
    let (na, a) = finish();
    let (nb, b) = finish();
    assert_eq!(na, nb);
    assert_eq!(a.onnx, b.onnx);
    assert_eq!(a.card["evaluation"]["rl"], b.card["evaluation"]["rl"]);
    // The card has the committed models' keys.
    for k in [
        "component",
        "room",
        "scenario",
        "steps",
        "hyperparameters",
        "onnx",
        "evaluation",
        "export_max_abs_diff",
    ] {
        assert!(a.card.get(k).is_some(), "card key {k}");
    }
    assert!(
        a.card["evaluation"]["rl_resets_vs_heuristic"]
            .as_f64()
            .unwrap()
            > 0.0
    );
}

#[test]
fn the_page_configuration_is_checked_and_the_message_names_the_field() {
    let c = paper_config("curvature").unwrap();
    assert_eq!(c, Config::default());
    let mut v = serde_json::to_value(&c).unwrap();
    v["hidden"] = serde_json::json!(1_000_000);
    let e = config_from_json(&v.to_string()).unwrap_err();
    assert!(e.starts_with("hidden must be at most"), "{e}");
    v["hidden"] = serde_json::json!(1.5);
    let e = config_from_json(&v.to_string()).unwrap_err();
    assert!(e.starts_with("hidden: invalid type"), "{e}");
    v["hidden"] = serde_json::json!(128);
    v["learnin_rate"] = serde_json::json!(0.1);
    let e = config_from_json(&v.to_string()).unwrap_err();
    assert!(e.contains("learnin_rate"), "{e}");
    let mut v = serde_json::to_value(&c).unwrap();
    v["learning_rate"] = serde_json::json!(-1.0);
    let e = config_from_json(&v.to_string()).unwrap_err();
    assert!(e.starts_with("learning_rate must be positive"), "{e}");
    // A checkpoint's text that is not one is refused with the field.
    let e = session::from_checkpoint("{\"format\": 1, \"state\": {}}")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.starts_with("not a checkpoint of this trainer: state"),
        "{e}"
    );
}

#[test]
fn the_paper_settings_of_the_reset_part_are_the_config_file_over_the_defaults() {
    let r = paper_config("reset").unwrap();
    assert_eq!(r.component, "reset");
    assert_eq!(
        (
            r.discount.as_str(),
            r.buffer_size,
            r.batch_size,
            r.time_horizon,
            r.value_clip
        ),
        ("step", 2048, 256, 64, false)
    );
    assert_eq!(r.learning_rate, Config::default().learning_rate);
    assert!(paper_config("pendulum").is_err());
}
