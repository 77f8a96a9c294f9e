//! With the `franka` feature: the runtime's forward kinematics against `franka-rs`'s native
//! FER model, which reproduces libfranka's model (Pinocchio on Franka's URDF) within 1e-9.
//! Run with `cargo test -p duet-stdlib --features franka --test franka_model`.
#![cfg(feature = "franka")]

use duet_stdlib::runtime::panda::{self, Limits};
use duet_stdlib::runtime::{HOME, Pose};
use franka::{Frame, Model};

/// A pose as franka's column-major 4×4.
fn column_major(pose: &Pose) -> [f64; 16] {
    let m = pose.to_homogeneous();
    let mut out = [0.0; 16];
    for (i, value) in out.iter_mut().enumerate() {
        *value = m[(i % 4, i / 4)];
    }
    out
}

#[test]
fn forward_kinematics_agrees_with_franka_rs() {
    let model = Model::native_fer();
    let identity = column_major(&Pose::identity());
    let hand = column_major(&panda::hand());
    let limits = Limits::PANDA;
    let mut configurations = vec![HOME];
    // A fixed spread over the joint ranges.
    for k in 0..20 {
        let mut q = [0.0; 7];
        for (j, angle) in q.iter_mut().enumerate() {
            let u = ((k * 7 + j * 3) % 11) as f64 / 10.0;
            *angle = limits.q_min[j] + (limits.q_max[j] - limits.q_min[j]) * u;
        }
        configurations.push(q);
    }
    for q in configurations {
        let chain = panda::chain(&q);
        let flange = model.pose_q(Frame::Flange, &q, &identity, &identity);
        let tcp = model.pose_q(Frame::EndEffector, &q, &hand, &identity);
        let ours = (column_major(&chain.flange), column_major(&chain.tcp));
        for i in 0..16 {
            assert!((flange[i] - ours.0[i]).abs() < 1e-9, "{q:?} flange[{i}]");
            assert!((tcp[i] - ours.1[i]).abs() < 1e-9, "{q:?} tcp[{i}]");
        }
        for (j, frame) in [
            Frame::Joint1,
            Frame::Joint2,
            Frame::Joint3,
            Frame::Joint4,
            Frame::Joint5,
            Frame::Joint6,
            Frame::Joint7,
        ]
        .into_iter()
        .enumerate()
        {
            let theirs = model.pose_q(frame, &q, &identity, &identity);
            let origin = chain.joints[j].translation.vector;
            for r in 0..3 {
                assert!(
                    (theirs[12 + r] - origin[r]).abs() < 1e-9,
                    "{q:?} joint {} origin",
                    j + 1
                );
            }
        }
    }
}
