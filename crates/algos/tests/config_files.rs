//! The algorithms' configs as files: the shared `PolicyGradientConfig` sits flat in each
//! algorithm's section, and a typo or a wrong type is still an error naming the field.

use rl_algos::{ReinforceConfig, TrpoConfig};
use serde_json::json;

#[test]
fn the_shared_part_is_written_flat_and_read_back() {
    let trpo = TrpoConfig::for_env(rl_envs::Pendulum::preset());
    let value = serde_json::to_value(&trpo).unwrap();
    for key in [
        "batch_size",
        "max_path_length",
        "advantage",
        "policy",
        "seed",
        "step_size",
    ] {
        assert!(value.get(key).is_some(), "{key} missing from {value}");
    }
    assert!(value.get("common").is_none());
    assert_eq!(serde_json::from_value::<TrpoConfig>(value).unwrap(), trpo);

    let reinforce = ReinforceConfig::for_env(rl_envs::PointMass::preset());
    let value = serde_json::to_value(&reinforce).unwrap();
    assert_eq!(value["max_path_length"], json!(50));
    assert_eq!(
        serde_json::from_value::<ReinforceConfig>(value).unwrap(),
        reinforce
    );
}

fn trpo_with(key: &str, v: serde_json::Value) -> String {
    let mut value = serde_json::to_value(TrpoConfig::default()).unwrap();
    value[key] = v;
    serde_json::from_value::<TrpoConfig>(value)
        .unwrap_err()
        .to_string()
}

#[test]
fn an_unknown_key_is_an_error_naming_it() {
    let err = trpo_with("stepsize", json!(0.1));
    assert!(err.contains("unknown field `stepsize`"), "{err}");
    let mut value = serde_json::to_value(ReinforceConfig::default()).unwrap();
    value["learning_rat"] = json!(0.1);
    let err = serde_json::from_value::<ReinforceConfig>(value)
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown field `learning_rat`"), "{err}");
}

#[test]
fn a_bad_value_in_the_shared_part_names_its_field() {
    let err = trpo_with("batch_size", json!("big"));
    assert!(
        err.contains("batch_size") && err.contains("invalid type"),
        "{err}"
    );
    let err = trpo_with("policy", json!({"init_std": "wide"}));
    assert!(err.contains("policy"), "{err}");
}
