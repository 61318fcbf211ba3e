//! How well can Pendulum-v1 be done at all? Dynamic programming on a grid of (angle, speed)
//! gives a near-optimal controller for the 200-step episode; rolled out with the env's own
//! dynamics from the evaluation starts `train` and `compare` use (resets seeded
//! `1_000_000 + 1000 * seed + i`, ten per training seed) and from 100 common starts, its
//! returns say what a policy's evaluation could reach on the same starts.
//!
//! `cargo run --release --example pendulum_optimum`
//!
//! With `-- --discount G` it solves the discounted problem a learner with discount `G`
//! optimises instead (a stationary controller, the values of infinite-horizon discounted
//! return) and rolls that out, still scored by the undiscounted 200-step return: what a
//! perfect optimiser of that objective would be evaluated at. At `G` 0.95 that is about 16
//! below the undiscounted optimum over seeds 0-4 (docs/findings/pendulum.md, "Pendulum-v1").
//!
//! With `-- --starts` it prints the evaluation starts themselves, one `reset_seed angle
//! speed` line each (seeds 0-14's ten, then the 100 common ones), for scoring another
//! library's policy from the same states (`scripts/peer/sb3_pendulum.py`).
//!
//! The grid's value function is interpolated, so the controller is near-optimal, not optimal:
//! its returns are lower bounds of the best achievable (one degree and 0.05 rad/s cells, 41
//! torques; halving the resolution changes the means by under 6).

use cassie_rl::core::Env;
use cassie_rl::envs::Pendulum;
use cassie_rl::envs::angle_normalize;
use std::f64::consts::PI;

const ANGLES: usize = 361;
const SPEEDS: usize = 321;
const TORQUES: usize = 41;
const HORIZON: usize = Pendulum::MAX_EPISODE_STEPS;

/// Where a grid point goes under one torque: the four cells around the next state, their
/// bilinear weights, and the step's reward.
struct Transition {
    cells: [u32; 4],
    weights: [f32; 4],
    reward: f32,
}

/// The values on the grid, interpolated at an angle and speed.
fn interpolate(values: &[f32], angle: f64, speed: f64) -> ([u32; 4], [f32; 4], f64) {
    let angle_step = 2.0 * PI / ANGLES as f64;
    let speed_step = 2.0 * Pendulum::MAX_SPEED / (SPEEDS - 1) as f64;
    let a = (angle_normalize(angle) + PI) / angle_step;
    let i0 = (a.floor() as usize) % ANGLES;
    let wa = a - a.floor();
    let i1 = (i0 + 1) % ANGLES;
    let s = (speed + Pendulum::MAX_SPEED) / speed_step;
    let j0 = (s.floor().max(0.0) as usize).min(SPEEDS - 2);
    let ws = s - j0 as f64;
    let cells = [i0, i1, i0, i1].map(|i| i as u32);
    let cells = [
        cells[0] * SPEEDS as u32 + j0 as u32,
        cells[1] * SPEEDS as u32 + j0 as u32,
        cells[2] * SPEEDS as u32 + j0 as u32 + 1,
        cells[3] * SPEEDS as u32 + j0 as u32 + 1,
    ];
    let weights = [
        (1.0 - wa) * (1.0 - ws),
        wa * (1.0 - ws),
        (1.0 - wa) * ws,
        wa * ws,
    ]
    .map(|w| w as f32);
    let value = cells
        .iter()
        .zip(&weights)
        .map(|(&c, &w)| f64::from(w) * f64::from(values.get(c as usize).copied().unwrap_or(0.0)))
        .sum();
    (cells, weights, value)
}

fn torque(k: usize, count: usize) -> f64 {
    -Pendulum::MAX_TORQUE + 2.0 * Pendulum::MAX_TORQUE * k as f64 / (count - 1) as f64
}

/// What the controller maximises: the episode's return (`values[k]` for `k` steps to go), or
/// the infinite-horizon return discounted by a factor in (0, 1) (one stationary `values`).
#[derive(Clone, Copy)]
enum Objective {
    Episode,
    Discounted(f32),
}

impl Objective {
    /// Sweeps of value iteration: the horizon, or enough that the discounted tail left out
    /// weighs under `1e-4` of the whole.
    fn sweeps(self) -> usize {
        match self {
            Objective::Episode => HORIZON,
            Objective::Discounted(g) => (1e-4f32.ln() / g.ln()).ceil() as usize,
        }
    }

    fn discount(self) -> f32 {
        match self {
            Objective::Episode => 1.0,
            Objective::Discounted(g) => g,
        }
    }

    /// The values to act on with `steps_to_go` steps left.
    fn to_go(self, values: &[Vec<f32>], steps_to_go: usize) -> &[f32] {
        match self {
            Objective::Episode => &values[steps_to_go - 1],
            Objective::Discounted(_) => values.last().expect("the converged values"),
        }
    }
}

/// `values[k]`: the best return with `k` steps to go on the grid (only the last kept for a
/// discounted objective).
fn value_iteration(objective: Objective) -> Vec<Vec<f32>> {
    let cells = ANGLES * SPEEDS;
    let empty = vec![0.0f32; 0];
    let mut transitions = Vec::with_capacity(cells * TORQUES);
    for i in 0..ANGLES {
        let angle = -PI + 2.0 * PI * i as f64 / ANGLES as f64;
        for j in 0..SPEEDS {
            let speed =
                -Pendulum::MAX_SPEED + 2.0 * Pendulum::MAX_SPEED * j as f64 / (SPEEDS - 1) as f64;
            for k in 0..TORQUES {
                let ([a, s], reward) = Pendulum::dynamics([angle, speed], torque(k, TORQUES));
                let (cells, weights, _) = interpolate(&empty, a, s);
                transitions.push(Transition {
                    cells,
                    weights,
                    reward: reward as f32,
                });
            }
        }
    }
    let gamma = objective.discount();
    let mut values = vec![vec![0.0f32; cells]];
    for _ in 0..objective.sweeps() {
        let next = values.last().expect("the terminal values");
        let current: Vec<f32> = transitions
            .chunks_exact(TORQUES)
            .map(|options| {
                options
                    .iter()
                    .map(|t| {
                        t.reward
                            + gamma
                                * t.cells
                                    .iter()
                                    .zip(&t.weights)
                                    .map(|(&c, &w)| w * next[c as usize])
                                    .sum::<f32>()
                    })
                    .fold(f32::NEG_INFINITY, f32::max)
            })
            .collect();
        if matches!(objective, Objective::Discounted(_)) {
            values.clear();
        }
        values.push(current);
    }
    values
}

/// One episode from `seed`'s reset with the greedy controller of `values` (201 torques tried
/// per step through the env's dynamics), stepped by the env itself: its return.
fn episode(objective: Objective, values: &[Vec<f32>], seed: u64) -> f64 {
    // Closed loop on the observations, as a policy is (the upright balance is unstable: a
    // state tracked beside the env would drift from it).
    let state_of = |o: &[f32]| [f64::from(o[1]).atan2(f64::from(o[0])), f64::from(o[2])];
    let mut env = Pendulum::new();
    let mut state = state_of(&env.reset(Some(seed)));
    let gamma = f64::from(objective.discount());
    let mut total = 0.0;
    for step in 0..HORIZON {
        let to_go = objective.to_go(values, HORIZON - step);
        let best = (0..201)
            .map(|k| {
                let u = torque(k, 201);
                let ([a, s], reward) = Pendulum::dynamics(state, u);
                (u, reward + gamma * interpolate(to_go, a, s).2)
            })
            .fold(
                (0.0, f64::NEG_INFINITY),
                |b, c| if c.1 > b.1 { c } else { b },
            );
        let result = env.step(&[best.0 as f32]).expect("a torque in range");
        total += result.reward;
        state = state_of(&result.observation);
    }
    total
}

/// The reset seeds of a training seed's ten evaluation episodes (`train` and `compare`).
fn evaluation_starts(seed: u64) -> impl Iterator<Item = u64> {
    (0..10).map(move |i| 1_000_000 + 1000 * seed + i)
}

/// The reset seeds of the 100 common starts (`evaluate --seed 5000000 --episodes 100`).
const COMMON_STARTS: std::ops::Range<u64> = 5_000_000..5_000_100;

/// The reset seeds `--starts` prints: training seeds 0-14's, then the common ones.
fn start_seeds() -> impl Iterator<Item = u64> {
    (0..15u64).flat_map(evaluation_starts).chain(COMMON_STARTS)
}

/// `--discount G` from the command line, checked to lie in (0, 1); `None` for `--starts`.
fn objective() -> Result<Option<Objective>, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => Ok(Some(Objective::Episode)),
        [flag] if flag == "--starts" => Ok(None),
        [flag, value] if flag == "--discount" => match value.parse::<f32>() {
            Ok(g) if g > 0.0 && g < 1.0 => Ok(Some(Objective::Discounted(g))),
            _ => Err(format!("--discount: {value:?} is not a number in (0, 1)")),
        },
        _ => Err(format!(
            "unexpected arguments {args:?}; usage: pendulum_optimum [--discount G | --starts]"
        )),
    }
}

fn main() {
    let objective = match objective() {
        Ok(Some(o)) => o,
        Ok(None) => {
            for seed in start_seeds() {
                let mut env = Pendulum::new();
                env.reset(Some(seed));
                println!("{seed} {:?} {:?}", env.state[0], env.state[1]);
            }
            return;
        }
        Err(message) => {
            eprintln!("pendulum_optimum: {message}");
            std::process::exit(2);
        }
    };
    let started = std::time::Instant::now();
    let values = value_iteration(objective);
    println!(
        "value iteration on {ANGLES} x {SPEEDS} cells, {TORQUES} torques, {} sweeps{}: {:.1} s",
        objective.sweeps(),
        match objective {
            Objective::Episode => String::new(),
            Objective::Discounted(g) => format!(" at discount {g}"),
        },
        started.elapsed().as_secs_f64()
    );
    match objective {
        Objective::Episode => println!(
            "near-optimal mean return over the ten evaluation starts of each training seed:"
        ),
        Objective::Discounted(g) => println!(
            "undiscounted return of the discount-{g} optimal controller over the ten evaluation starts of each training seed:"
        ),
    }
    let mut means = Vec::new();
    for seed in 0..6u64 {
        let returns: Vec<f64> = evaluation_starts(seed)
            .map(|start| episode(objective, &values, start))
            .collect();
        let mean = returns.iter().sum::<f64>() / returns.len() as f64;
        means.push(mean);
        let each: Vec<String> = returns.iter().map(|r| format!("{r:.0}")).collect();
        println!("  seed {seed}: {mean:8.1}   ({})", each.join(" "));
    }
    println!("  seeds 0-4: {:.1}", means[..5].iter().sum::<f64>() / 5.0);
    let common: f64 = COMMON_STARTS
        .map(|start| episode(objective, &values, start))
        .sum::<f64>()
        / COMMON_STARTS.count() as f64;
    println!("100 common starts (`evaluate --seed 5000000 --episodes 100`): {common:.1}");
}
