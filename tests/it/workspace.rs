//! `cctk workspace`: the JSON contract, agreement with the library, the picture, refusals.

use crate::cli::{ok_json, refused};
use cc_toolkit::kinematics::Robot;
use cc_toolkit::kinematics::workspace::{Workspace, WorkspaceSettings};

#[test]
fn workspace_contract_matches_the_library() {
    let dir = std::env::temp_dir().join(format!("cctk-ws-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("ws.svg");
    let svg_arg = svg.to_str().unwrap();
    let v = ok_json(
        &[
            "workspace",
            "--samples",
            "5000",
            "--voxel",
            "0.03",
            "--plot",
            svg_arg,
        ],
        "",
    );
    let lib = Workspace::sample(
        &Robot::origami_arm(),
        &WorkspaceSettings {
            samples: 5000,
            voxel: 0.03,
            ..WorkspaceSettings::default()
        },
    )
    .unwrap();
    assert_eq!(v["samples"], 5000);
    assert_eq!(v["bounds"]["min"][0].as_f64().unwrap(), lib.bounds.min[0]);
    assert_eq!(v["bounds"]["max"][2].as_f64().unwrap(), lib.bounds.max[2]);
    assert_eq!(v["volume_m3"].as_f64().unwrap(), lib.volume());
    let voxels = v["voxels"].as_array().unwrap();
    assert_eq!(voxels.len(), lib.voxels.len());
    for (j, l) in voxels.iter().zip(&lib.voxels) {
        assert_eq!(j["count"].as_u64().unwrap() as usize, l.count);
        assert_eq!(j["dexterity"].as_f64().unwrap(), l.dexterity);
        assert_eq!(j["center"][1].as_f64().unwrap(), l.center[1]);
    }
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg") && text.contains("x–z cross-section"));
    // The thread count does not change the output.
    let one = ok_json(
        &[
            "workspace",
            "--samples",
            "3000",
            "--sampling",
            "tendon",
            "--threads",
            "1",
        ],
        "",
    );
    let three = ok_json(
        &[
            "workspace",
            "--samples",
            "3000",
            "--sampling",
            "tendon",
            "--threads",
            "3",
        ],
        "",
    );
    assert_eq!(one, three);
    assert_eq!(one["sampling"], "tendon");
    // A grid reports the size it used.
    let grid = ok_json(&["workspace", "--samples", "600", "--sampling", "grid"], "");
    assert_eq!(grid["samples"], 512);
    // Refusals name the option.
    let e = refused(&["workspace", "--samples", "0"], "");
    assert!(e.contains("samples"), "{e}");
    let e = refused(&["workspace", "--voxel=-1"], "");
    assert!(e.contains("voxel"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
