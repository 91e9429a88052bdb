//! The MCAP export reads back with the mcap crate.

use super::fixture::{full, tmp};
use cordon::replay::export_mcap;
use std::collections::BTreeMap;

#[test]
fn mcap_has_magic_schemas_channels_and_simulated_time() {
    let f = full();
    let out = tmp("mcap").join("run.mcap");
    let e = export_mcap(&f.dir, &out).unwrap();
    assert_eq!(e.files, vec![out.clone()]);
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"\x89MCAP0\r\n"));
    assert!(bytes.ends_with(b"\x89MCAP0\r\n"));
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
    let mut topics = BTreeMap::new();
    for c in summary.channels.values() {
        let s = c.schema.as_ref().expect("every channel has a schema");
        topics.insert(c.topic.clone(), (s.name.clone(), s.encoding.clone(), c.message_encoding.clone()));
    }
    assert_eq!(topics["/scene"], ("foxglove.SceneUpdate".into(), "protobuf".into(), "protobuf".into()));
    assert_eq!(topics["/events"], ("foxglove.Log".into(), "protobuf".into(), "protobuf".into()));
    assert_eq!(topics["/mission"], ("cordon.Mission".into(), "jsonschema".into(), "json".into()));
    let stats = summary.stats.expect("statistics");
    let dt_ns = (f.model.dt() * 1e9).round() as u64;
    assert_eq!(stats.message_start_time, 0);
    assert_eq!(stats.message_end_time, (f.ticks - 1) * dt_ns);
    // one /mission message per tick; its JSON has phi_g
    let mut mission = 0u64;
    let mut scenes = 0u64;
    let mut events = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        match m.channel.topic.as_str() {
            "/mission" => {
                if mission == 0 {
                    let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                    assert_eq!(v["tick"], 0);
                    assert!(v["phi_g"].as_f64().unwrap() > 0.0);
                    assert_eq!(v["phase"], "converge"); // globals(0): Assign -> Converge on the first tick
                }
                mission += 1;
            }
            "/scene" => {
                if scenes == 0 {
                    use foxglove::Decode;
                    let u = foxglove::schemas::SceneUpdate::decode(&m.data[..]).unwrap();
                    let ids: Vec<&str> = u.entities.iter().map(|e| e.id.as_str()).collect();
                    for id in ["ugvs", "rays", "uavs", "footprints", "target", "columns", "guard_points", "goals"] {
                        assert!(ids.contains(&id), "{id} missing from {ids:?}");
                    }
                    let ugvs = u.entities.iter().find(|e| e.id == "ugvs").unwrap();
                    assert_eq!(ugvs.cubes.len(), 38);
                    let g = u.entities.iter().find(|e| e.id == "guard_points").unwrap();
                    assert_eq!(g.spheres.len(), 38);
                    let rays = u.entities.iter().find(|e| e.id == "rays").unwrap();
                    assert_eq!(rays.lines[0].points.len(), 38 * 8);
                    assert_eq!(u.entities[0].frame_id, "map");
                }
                scenes += 1
            }
            "/events" => events.push(m.log_time),
            t => panic!("unexpected topic {t}"),
        }
    }
    assert_eq!(mission, f.ticks);
    assert!(scenes >= f.ticks / f.model.scenario.run.log_every);
    // converge, go, column 1 entered, 3 switches, done, the detection
    assert_eq!(events.len(), 8, "{events:?}");
    assert!(summary.schemas.values().any(|s| s.name == "foxglove.SceneUpdate" && !s.data.is_empty()));
}
