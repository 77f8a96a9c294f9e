//! Trajectories: joint-space motions of one arm and coordinated motions of two arms carrying
//! one object, both from rest to rest, sampled uniformly in time and checked against every
//! joint and Cartesian limit at the samples.
//!
//! - A **joint motion** is Ruckig's time-optimal, jerk-limited, time-synchronised profile
//!   between two configurations under the joint limits (scaled by the speed scale), then slowed
//!   by uniform time scaling until the TCP's speed, acceleration, jerk and angular speed are
//!   within their limits too. Slowing q(t) to q(t/k) divides velocities by k, accelerations by
//!   k² and jerks by k³ and keeps both ends at rest, so one factor fixes every excess.
//! - A **carry** plans the object's path, not the arms': position on a straight line and
//!   orientation on the shortest arc, one jerk-limited timing law s(t) from 0 to 1 (Ruckig,
//!   one degree of freedom), and each arm's TCP at object × (its grasp offset)⁻¹ at every
//!   sample, solved by inverse kinematics warm-started from the previous sample. The same time
//!   scaling slows the one timing law until both arms' joint and Cartesian motions are within
//!   the limits, so the arms never leave the rigid grasp.
//!
//! Limits are checked by finite differences of the samples, padded with rest before and after
//! (a velocity or acceleration step at either end shows up as an excess). Differences of a
//! sampled curve never exceed the curve's own extreme derivatives, so Ruckig's profiles pass
//! exactly; what the samples do not see between them is below the sampling's resolution.

use std::fmt;

use nalgebra::Vector3;
use rsruckig::prelude::{DataArrayOrVec, InputParameter, Ruckig, ThrowErrorHandler, Trajectory};

use super::panda::{self, Chain, IkParams, Joints, Limits};
use super::pose::{Pose, interpolate};

/// A motion of one arm sampled uniformly in time from `t = 0` to its end, from rest to rest.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMotion {
    /// Time between samples (s).
    pub dt_s: f64,
    /// Configurations at 0, dt, 2 dt, …; one sample is a motion that stays put.
    pub samples: Vec<Joints>,
}

impl JointMotion {
    /// A motion that stays at `q`.
    pub fn still(q: Joints, dt_s: f64) -> JointMotion {
        JointMotion {
            dt_s,
            samples: vec![q],
        }
    }

    /// How long it takes (s).
    pub fn duration_s(&self) -> f64 {
        self.dt_s * self.samples.len().saturating_sub(1) as f64
    }

    /// The first configuration.
    pub fn first(&self) -> Joints {
        self.samples.first().copied().unwrap_or([0.0; 7])
    }

    /// The last configuration.
    pub fn last(&self) -> Joints {
        self.samples.last().copied().unwrap_or([0.0; 7])
    }

    /// The configuration at time `t` (clamped to the motion), by cubic Hermite interpolation
    /// between samples with central-difference velocities (zero at both ends), for a controller
    /// running faster than the samples (the Panda's 1 kHz loop).
    pub fn at(&self, t: f64) -> Joints {
        let n = self.samples.len();
        if n < 2 || self.dt_s.is_nan() || self.dt_s <= 0.0 {
            return self.first();
        }
        let x = (t / self.dt_s).clamp(0.0, (n - 1) as f64);
        let i = (x.floor() as usize).min(n - 2);
        let u = x - i as f64;
        let velocity = |k: usize, j: usize| {
            if k == 0 || k == n - 1 {
                0.0
            } else {
                (self.samples[k + 1][j] - self.samples[k - 1][j]) / 2.0
            }
        };
        let (h00, h10, h01, h11) = (
            2.0 * u * u * u - 3.0 * u * u + 1.0,
            u * u * u - 2.0 * u * u + u,
            -2.0 * u * u * u + 3.0 * u * u,
            u * u * u - u * u,
        );
        let mut q = [0.0; 7];
        for (j, value) in q.iter_mut().enumerate() {
            *value = h00 * self.samples[i][j]
                + h10 * velocity(i, j)
                + h01 * self.samples[i + 1][j]
                + h11 * velocity(i + 1, j);
        }
        q
    }
}

/// What a limit bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A joint's angle (joint index 0–6).
    JointPosition(usize),
    /// A joint's speed.
    JointVelocity(usize),
    /// A joint's acceleration.
    JointAcceleration(usize),
    /// A joint's jerk.
    JointJerk(usize),
    /// The TCP's speed.
    TcpSpeed,
    /// The TCP's acceleration.
    TcpAcceleration,
    /// The TCP's jerk.
    TcpJerk,
    /// The TCP's angular speed.
    TcpRotationSpeed,
}

impl Quantity {
    /// The unit of its values.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::JointPosition(_) => "rad",
            Quantity::JointVelocity(_) => "rad/s",
            Quantity::JointAcceleration(_) => "rad/s²",
            Quantity::JointJerk(_) => "rad/s³",
            Quantity::TcpSpeed => "m/s",
            Quantity::TcpAcceleration => "m/s²",
            Quantity::TcpJerk => "m/s³",
            Quantity::TcpRotationSpeed => "rad/s",
        }
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Quantity::JointPosition(j) => write!(f, "joint {} angle", j + 1),
            Quantity::JointVelocity(j) => write!(f, "joint {} velocity", j + 1),
            Quantity::JointAcceleration(j) => write!(f, "joint {} acceleration", j + 1),
            Quantity::JointJerk(j) => write!(f, "joint {} jerk", j + 1),
            Quantity::TcpSpeed => write!(f, "TCP speed"),
            Quantity::TcpAcceleration => write!(f, "TCP acceleration"),
            Quantity::TcpJerk => write!(f, "TCP jerk"),
            Quantity::TcpRotationSpeed => write!(f, "TCP angular speed"),
        }
    }
}

/// The largest value of a quantity along a motion, against its limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// What was measured.
    pub quantity: Quantity,
    /// Its largest magnitude (or, for an angle, the angle furthest past a limit).
    pub value: f64,
    /// The limit it is held to.
    pub limit: f64,
    /// When along the motion (s).
    pub at_s: f64,
}

impl Peak {
    /// value / limit: above 1 is over the limit.
    pub fn ratio(&self) -> f64 {
        match self.quantity {
            // An angle has no ratio: past the limit is over by any amount.
            Quantity::JointPosition(_) => {
                if self.value.abs() > self.limit.abs() {
                    f64::INFINITY
                } else {
                    0.0
                }
            }
            Quantity::JointVelocity(_)
            | Quantity::JointAcceleration(_)
            | Quantity::JointJerk(_)
            | Quantity::TcpSpeed
            | Quantity::TcpAcceleration
            | Quantity::TcpJerk
            | Quantity::TcpRotationSpeed => self.value / self.limit,
        }
    }
}

impl fmt::Display for Peak {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unit = self.quantity.unit();
        write!(
            f,
            "{} {:.4} {unit} over its limit {:.4} {unit} at t = {:.3} s",
            self.quantity, self.value, self.limit, self.at_s
        )
    }
}

/// The worst peak of each derivative order of one arm's motion, and any angle out of limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peaks {
    /// Highest velocity ratio (joint, TCP or angular).
    pub velocity: Peak,
    /// Highest acceleration ratio (joint or TCP).
    pub acceleration: Peak,
    /// Highest jerk ratio (joint or TCP).
    pub jerk: Peak,
    /// A joint angle outside its limits, if any.
    pub position: Option<Peak>,
}

/// Relative slack on a limit for floating-point rounding.
const SLACK: f64 = 1e-6;

impl Peaks {
    /// The first peak over its limit: an angle, then velocity, acceleration, jerk.
    pub fn violation(&self) -> Option<Peak> {
        if let Some(position) = self.position {
            return Some(position);
        }
        [self.velocity, self.acceleration, self.jerk]
            .into_iter()
            .find(|peak| peak.ratio() > 1.0 + SLACK)
    }

    /// The uniform time-scaling factor that brings every rate within its limit.
    fn slowdown(&self) -> f64 {
        self.velocity
            .ratio()
            .max(self.acceleration.ratio().sqrt())
            .max(self.jerk.ratio().cbrt())
            .max(1.0)
    }
}

/// Measures one arm's sampled motion (`chains` are the samples' forward kinematics).
pub fn peaks(motion: &JointMotion, chains: &[Chain], limits: &Limits) -> Peaks {
    let dt = motion.dt_s;
    let n = motion.samples.len();
    let zero = |quantity| Peak {
        quantity,
        value: 0.0,
        limit: 1.0,
        at_s: 0.0,
    };
    let mut result = Peaks {
        velocity: zero(Quantity::TcpSpeed),
        acceleration: zero(Quantity::TcpAcceleration),
        jerk: zero(Quantity::TcpJerk),
        position: None,
    };
    for (i, q) in motion.samples.iter().enumerate() {
        for (j, &angle) in q.iter().enumerate() {
            let (low, high) = (limits.q_min[j], limits.q_max[j]);
            if angle < low - SLACK || angle > high + SLACK {
                result.position.get_or_insert(Peak {
                    quantity: Quantity::JointPosition(j),
                    value: angle,
                    limit: if angle < low { low } else { high },
                    at_s: i as f64 * dt,
                });
            }
        }
    }
    if n < 2 || dt.is_nan() || dt <= 0.0 {
        return result;
    }
    // Padded with three rest samples at each end: index k of the padded sequence.
    let pad = 3;
    let total = n + 2 * pad;
    let index = |k: usize| k.saturating_sub(pad).min(n - 1);
    let q = |k: usize| &motion.samples[index(k)];
    let p = |k: usize| chains[index(k)].tcp.translation.vector;
    let mut consider = |peak: Peak, slot: usize| {
        let current = match slot {
            0 => &mut result.velocity,
            1 => &mut result.acceleration,
            _ => &mut result.jerk,
        };
        if peak.ratio() > current.ratio() {
            *current = peak;
        }
    };
    let time = |k: usize| (k as f64 - pad as f64) * dt;
    for k in 0..total - 1 {
        let (a, b) = (q(k), q(k + 1));
        for j in 0..7 {
            consider(
                Peak {
                    quantity: Quantity::JointVelocity(j),
                    value: ((b[j] - a[j]) / dt).abs(),
                    limit: limits.velocity[j],
                    at_s: time(k),
                },
                0,
            );
        }
        consider(
            Peak {
                quantity: Quantity::TcpSpeed,
                value: (p(k + 1) - p(k)).norm() / dt,
                limit: limits.cartesian_velocity,
                at_s: time(k),
            },
            0,
        );
        let (ra, rb) = (
            &chains[index(k)].tcp.rotation,
            &chains[index(k + 1)].tcp.rotation,
        );
        consider(
            Peak {
                quantity: Quantity::TcpRotationSpeed,
                value: ra.angle_to(rb) / dt,
                limit: limits.rotation_velocity,
                at_s: time(k),
            },
            0,
        );
        if k >= 1 {
            let (z, a, b) = (q(k - 1), q(k), q(k + 1));
            for j in 0..7 {
                consider(
                    Peak {
                        quantity: Quantity::JointAcceleration(j),
                        value: ((b[j] - 2.0 * a[j] + z[j]) / (dt * dt)).abs(),
                        limit: limits.acceleration[j],
                        at_s: time(k),
                    },
                    1,
                );
            }
            let second: Vector3<f64> = p(k + 1) - 2.0 * p(k) + p(k - 1);
            consider(
                Peak {
                    quantity: Quantity::TcpAcceleration,
                    value: second.norm() / (dt * dt),
                    limit: limits.cartesian_acceleration,
                    at_s: time(k),
                },
                1,
            );
        }
        if k >= 1 && k + 2 < total {
            let (z, a, b, c) = (q(k - 1), q(k), q(k + 1), q(k + 2));
            for j in 0..7 {
                consider(
                    Peak {
                        quantity: Quantity::JointJerk(j),
                        value: ((c[j] - 3.0 * b[j] + 3.0 * a[j] - z[j]) / (dt * dt * dt)).abs(),
                        limit: limits.jerk[j],
                        at_s: time(k),
                    },
                    2,
                );
            }
            let third: Vector3<f64> = p(k + 2) - 3.0 * p(k + 1) + 3.0 * p(k) - p(k - 1);
            consider(
                Peak {
                    quantity: Quantity::TcpJerk,
                    value: third.norm() / (dt * dt * dt),
                    limit: limits.cartesian_jerk,
                    at_s: time(k),
                },
                2,
            );
        }
    }
    result
}

/// Why a motion could not be planned, and which arm (index 0 or 1 of the motion's arms) it
/// concerns when one does.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanError {
    /// The trajectory generator refused the input.
    Generator(String),
    /// Over a limit even after slowing down as far as allowed.
    Limit {
        /// Which arm of the motion.
        arm: usize,
        /// The worst excess.
        peak: Peak,
    },
    /// A carry's path leaves an arm's reach.
    PathUnreachable {
        /// Which arm of the motion.
        arm: usize,
        /// Where along the path (0–1).
        at_fraction: f64,
        /// The residual of inverse kinematics there.
        unreachable: panda::Unreachable,
    },
    /// A carry's path needs a jump of the arm's configuration (a singularity or a joint limit
    /// on the way).
    PathDiscontinuity {
        /// Which arm of the motion.
        arm: usize,
        /// Where along the path (0–1).
        at_fraction: f64,
        /// The largest joint step between neighbouring samples (rad).
        step_rad: f64,
    },
}

/// A planned motion of one or two arms, with the forward kinematics of every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// One motion per arm, all with the same samples' times.
    pub motions: Vec<JointMotion>,
    /// The frames of every sample of every arm (base frames).
    pub chains: Vec<Vec<Chain>>,
    /// The time scaling applied to the fastest plan (1 = as fast as the joint limits allow).
    pub slowdown: f64,
}

/// Samples `arms` at `n` points of the unscaled duration, then slows down until every arm's
/// samples are within the limits.
fn time_scaled<F>(
    duration_s: f64,
    dt_s: f64,
    limits: &Limits,
    mut sample: F,
) -> Result<Planned, PlanError>
where
    F: FnMut(&[f64]) -> Result<Vec<Vec<Joints>>, PlanError>,
{
    // A plan longer than this many times the fastest one is a plan that should not run.
    const MAX_SLOWDOWN: f64 = 200.0;
    let mut k = 1.0_f64;
    let mut last = None;
    for _ in 0..12 {
        let n = ((k * duration_s / dt_s).ceil() as usize).max(1) + 1;
        let times: Vec<f64> = (0..n)
            .map(|i| duration_s * i as f64 / (n - 1) as f64)
            .collect();
        let dt = k * duration_s / (n - 1) as f64;
        let arms = sample(&times)?;
        let mut worst = 1.0_f64;
        let mut motions = Vec::with_capacity(arms.len());
        let mut chains = Vec::with_capacity(arms.len());
        let mut violation = None;
        for (index, samples) in arms.into_iter().enumerate() {
            let motion = JointMotion { dt_s: dt, samples };
            let frames: Vec<Chain> = motion.samples.iter().map(panda::chain).collect();
            let measured = peaks(&motion, &frames, limits);
            if let Some(position) = measured.position {
                return Err(PlanError::Limit {
                    arm: index,
                    peak: position,
                });
            }
            if violation.is_none() {
                violation = measured.violation().map(|peak| (index, peak));
            }
            worst = worst.max(measured.slowdown());
            motions.push(motion);
            chains.push(frames);
        }
        match violation {
            None => {
                return Ok(Planned {
                    motions,
                    chains,
                    slowdown: k,
                });
            }
            Some((arm, peak)) => last = Some(PlanError::Limit { arm, peak }),
        }
        if k * worst > MAX_SLOWDOWN {
            break;
        }
        // A little more than needed: resampling moves the samples.
        k *= worst * 1.001;
    }
    Err(last.unwrap_or_else(|| PlanError::Generator("no plan within the limits".into())))
}

/// A jerk-limited rest-to-rest profile of `DOF` coordinates.
fn ruckig<const DOF: usize>(
    from: &[f64; DOF],
    to: &[f64; DOF],
    velocity: &[f64; DOF],
    acceleration: &[f64; DOF],
    jerk: &[f64; DOF],
) -> Result<Trajectory<DOF>, PlanError> {
    let mut input = InputParameter::<DOF>::new(None);
    for i in 0..DOF {
        input.current_position[i] = from[i];
        input.target_position[i] = to[i];
        input.max_velocity[i] = velocity[i];
        input.max_acceleration[i] = acceleration[i];
        input.max_jerk[i] = jerk[i];
    }
    let mut generator = Ruckig::<DOF, ThrowErrorHandler>::new(None, 0.001);
    let mut trajectory = Trajectory::<DOF>::new(None);
    generator
        .calculate(&input, &mut trajectory)
        .map_err(|error| PlanError::Generator(error.to_string()))?;
    Ok(trajectory)
}

fn position_at<const DOF: usize>(trajectory: &Trajectory<DOF>, t: f64) -> [f64; DOF] {
    let mut position = DataArrayOrVec::<f64, DOF>::new(None, 0.0);
    trajectory.at_time(
        t,
        &mut Some(&mut position),
        &mut None,
        &mut None,
        &mut None,
        &mut None,
    );
    let mut out = [0.0; DOF];
    for (i, value) in out.iter_mut().enumerate() {
        *value = position[i];
    }
    out
}

/// The joint motion from `from` to `to`: Ruckig under the joint limits scaled by
/// `speed_scale` ([`Limits::scaled`]), slowed until the scaled Cartesian limits hold too,
/// sampled every `dt_s` at most.
pub fn plan_joint(
    from: &Joints,
    to: &Joints,
    limits: &Limits,
    speed_scale: f64,
    dt_s: f64,
) -> Result<Planned, PlanError> {
    let still = (0..7).all(|j| (to[j] - from[j]).abs() < 1e-12);
    if still {
        let motion = JointMotion::still(*from, dt_s);
        return Ok(Planned {
            chains: vec![vec![panda::chain(from)]],
            motions: vec![motion],
            slowdown: 1.0,
        });
    }
    let planning = limits.scaled(speed_scale);
    let trajectory = ruckig(
        from,
        to,
        &planning.velocity,
        &planning.acceleration,
        &planning.jerk,
    )?;
    let duration = trajectory.get_duration();
    time_scaled(duration, dt_s, &planning, |times| {
        let samples: Vec<Joints> = times
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                // The ends exactly, not as the profile's arithmetic rounds them.
                if i == 0 {
                    *from
                } else if i + 1 == times.len() {
                    *to
                } else {
                    position_at(&trajectory, t)
                }
            })
            .collect();
        Ok(vec![samples])
    })
}

/// One arm of a carry: where it stands, where it starts, and how it holds the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarryArm {
    /// The arm's base in the world.
    pub base: Pose,
    /// Its configuration at the start (its TCP at object × offset⁻¹).
    pub start: Joints,
    /// The object's pose in the TCP's frame, fixed by the grasp.
    pub offset: Pose,
}

/// The coordinated motion of two arms moving one rigidly held object from `from` to `to`
/// (world poses of the object).
pub fn plan_carry(
    from: &Pose,
    to: &Pose,
    arms: &[CarryArm; 2],
    limits: &Limits,
    ik: &IkParams,
    speed_scale: f64,
    dt_s: f64,
) -> Result<Planned, PlanError> {
    let length = (to.translation.vector - from.translation.vector).norm();
    let angle = from.rotation.angle_to(&to.rotation);
    if length < 1e-9 && angle < 1e-9 {
        return Ok(Planned {
            motions: arms
                .iter()
                .map(|arm| JointMotion::still(arm.start, dt_s))
                .collect(),
            chains: arms
                .iter()
                .map(|arm| vec![panda::chain(&arm.start)])
                .collect(),
            slowdown: 1.0,
        });
    }
    // The first timing law moves the object itself at the Cartesian limits (an angle counts
    // as the arc it sweeps at the speed ratio of the two limits); the time scaling then slows
    // it for the arms.
    let effective = length
        .max(angle * limits.cartesian_velocity / limits.rotation_velocity)
        .max(1e-6);
    let planning = limits.scaled(speed_scale);
    // In metres along the path, not as a fraction of it: the limits divided by a
    // sub-millimetre path are numbers Ruckig's solver cannot handle.
    let law = ruckig::<1>(
        &[0.0],
        &[effective],
        &[planning.cartesian_velocity],
        &[planning.cartesian_acceleration],
        &[planning.cartesian_jerk],
    )?;
    let duration = law.get_duration();
    let tracking = IkParams {
        restarts: false,
        ..*ik
    };
    // Joint steps beyond this between samples are a jump, not a motion.
    const MAX_STEP_RAD: f64 = 0.25;
    time_scaled(duration, dt_s, &planning, |times| {
        let mut out = Vec::with_capacity(2);
        for (index, arm) in arms.iter().enumerate() {
            let inverse_base = arm.base.inverse();
            let grip = arm.offset.inverse();
            let mut q = arm.start;
            let mut samples = Vec::with_capacity(times.len());
            for (i, &t) in times.iter().enumerate() {
                let fraction = if i + 1 == times.len() {
                    1.0
                } else {
                    (position_at(&law, t)[0] / effective).clamp(0.0, 1.0)
                };
                if i == 0 {
                    samples.push(q);
                    continue;
                }
                let object = interpolate(from, to, fraction);
                let target = inverse_base * object * grip;
                let next = panda::solve(&target, &q, limits, &tracking).map_err(|unreachable| {
                    PlanError::PathUnreachable {
                        arm: index,
                        at_fraction: fraction,
                        unreachable,
                    }
                })?;
                let step = (0..7).map(|j| (next[j] - q[j]).abs()).fold(0.0, f64::max);
                if step > MAX_STEP_RAD {
                    return Err(PlanError::PathDiscontinuity {
                        arm: index,
                        at_fraction: fraction,
                        step_rad: step,
                    });
                }
                q = next;
                samples.push(q);
            }
            out.push(samples);
        }
        Ok(out)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runtime::panda::HOME;

    #[test]
    fn the_carry_timing_law_of_a_sub_millimetre_path_is_solvable() {
        // A carry of 0.28 mm (an assembly's last nudge) as a law from 0 to 1 of the path
        // divides the limits by the length, and Ruckig fails on them; in metres it solves.
        let effective = 1.7 / 6_065.412_682_447_524;
        let as_fraction = ruckig::<1>(
            &[0.0],
            &[1.0],
            &[6_065.412_682_447_524],
            &[46_382.567_571_657_535],
            &[23_191_283.785_828_77],
        );
        assert!(
            as_fraction.is_err(),
            "Ruckig learned to solve it: simplify plan_carry"
        );
        let limits = Limits::PANDA;
        let law = ruckig::<1>(
            &[0.0],
            &[effective],
            &[limits.cartesian_velocity],
            &[limits.cartesian_acceleration],
            &[limits.cartesian_jerk],
        )
        .unwrap();
        assert!(law.get_duration() > 0.0);
    }

    #[test]
    fn a_joint_motion_is_at_rest_at_both_ends_and_within_the_limits() {
        let to = [0.8, 0.2, -0.4, -1.5, 0.6, 2.2, -0.3];
        let planned = plan_joint(&HOME, &to, &Limits::PANDA, 1.0, 0.004).unwrap();
        let motion = &planned.motions[0];
        assert_eq!(motion.first(), HOME);
        assert_eq!(motion.last(), to);
        let measured = peaks(motion, &planned.chains[0], &Limits::PANDA);
        assert_eq!(measured.violation(), None, "{measured:?}");
        // Rest at both ends: from rest with zero acceleration, the first step is at most
        // jerk · dt³ / 6, and so is the last.
        let n = motion.samples.len();
        let dt = motion.dt_s;
        for j in 0..7 {
            let most = Limits::PANDA.jerk[j] * dt.powi(3) / 6.0 * 1.001;
            assert!((motion.samples[1][j] - motion.samples[0][j]).abs() <= most);
            assert!((motion.samples[n - 1][j] - motion.samples[n - 2][j]).abs() <= most);
        }
        // Interpolation between samples passes through them.
        assert_eq!(motion.at(0.0), HOME);
        assert_eq!(motion.at(motion.duration_s() + 1.0), to);
    }

    #[test]
    fn a_small_speed_scale_makes_a_slower_motion() {
        let to = [0.5, 0.0, 0.0, -2.0, 0.0, 2.0, 0.5];
        let fast = plan_joint(&HOME, &to, &Limits::PANDA, 1.0, 0.004).unwrap();
        let slow = plan_joint(&HOME, &to, &Limits::PANDA, 0.25, 0.004).unwrap();
        assert!(slow.motions[0].duration_s() > 3.0 * fast.motions[0].duration_s());
    }
}
