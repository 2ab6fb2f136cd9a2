//! Bad scenarios are refused before anything runs, naming the field and the reason.

mod common;

use coop_core::scenario::{GraphSpec, Plan, from_json_str, from_toml_str};

fn field_of(s: coop_core::ScenarioSpec) -> String {
    match Plan::build(s) {
        Err(coop_core::CoreError::Scenario(e)) => e.field,
        Err(e) => panic!("expected a scenario error, got {e}"),
        Ok(_) => panic!("expected a scenario error, got a valid plan"),
    }
}

fn base() -> coop_core::ScenarioSpec {
    common::berman(&[0.0, 60.0, 120.0, 180.0, 240.0, 300.0], 0.08, 0.0, 1.0)
}

#[test]
fn each_bad_field_is_named() {
    let mut s = base();
    s.robots.truncate(1);
    assert_eq!(field_of(s), "robots");
    let mut s = base();
    s.dt_s = 0.0;
    assert_eq!(field_of(s), "dt_s");
    let mut s = base();
    s.duration_s = 0.001;
    assert_eq!(field_of(s), "duration_s");
    let mut s = base();
    s.payload.mass_kg = Some(f64::NAN);
    assert_eq!(field_of(s), "payload.mass_kg");
    let mut s = base();
    s.initial.twist[2] = f64::INFINITY;
    assert_eq!(field_of(s), "initial.twist[2]");
    let mut s = base();
    s.payload.mass_kg = Some(-1.0);
    assert_eq!(field_of(s), "payload.mass_kg");
    let mut s = base();
    s.payload.inertia_kg_m2 = Some(0.0);
    assert_eq!(field_of(s), "payload.inertia_kg_m2");
    let mut s = base();
    s.robots[3].attach_m = s.robots[1].attach_m;
    assert_eq!(field_of(s), "robots[3].attach_m");
    let mut s = base();
    s.channel.drop_prob = 1.5;
    assert_eq!(field_of(s), "channel.drop_prob");
    let mut s = base();
    s.channel.latency_rounds = 0;
    assert_eq!(field_of(s), "channel.latency_rounds");
    let mut s = base();
    s.graph = GraphSpec::Explicit {
        edges: vec![[0, 1], [1, 9]],
    };
    assert_eq!(field_of(s), "graph.edges[1]");
    let mut s = base();
    s.algorithm = coop_core::scenario::AlgorithmSpec::TransportPi(
        coop_core::algorithms::transport_pi::TransportPiGains {
            k: f64::NAN,
            k_i: 0.0,
            v_des_m_s: [0.1, 0.0],
        },
    );
    assert_eq!(field_of(s), "algorithm.k");
}

const TOML: &str = r#"
duration_s = 1.0
dt_s = 0.01
[payload]
shape = { kind = "disc", radius_m = 0.5 }
mass_kg = 1.0
[[robots]]
attach_m = [0.5, 0.0]
[[robots]]
attach_m = [-0.5, 0.0]
[algorithm]
kind = "transport_pi"
k = 0.1
v_des_m_s = [0.1, 0.0]
"#;

#[test]
fn toml_and_json_parse_and_unknown_keys_are_named() {
    let s = from_toml_str(TOML).unwrap();
    assert_eq!(s.robots.len(), 2);
    let e =
        from_toml_str(&TOML.replace("mass_kg = 1.0", "mass_kg = 1.0\nmas_kg = 2.0")).unwrap_err();
    assert_eq!(e.field, "payload.mas_kg", "{e}");
    let e = from_toml_str(&format!("speed = 3\n{TOML}")).unwrap_err();
    assert_eq!(e.field, "speed", "{e}");
    let e = from_toml_str(&TOML.replace("mass_kg = 1.0", "mass_kg = nan"))
        .map(Plan::build)
        .unwrap()
        .unwrap_err();
    assert!(e.to_string().starts_with("payload.mass_kg"), "{e}");
    let json = serde_json::to_string(&s).unwrap();
    assert_eq!(from_json_str(&json).unwrap(), s);
    let e = from_json_str(&json.replace("\"seed\"", "\"sed\"")).unwrap_err();
    assert_eq!(e.field, "sed", "{e}");
}
