//! How a saved `cassie-stand` policy stands, step by step: pelvis height and pitch, each
//! foot's offset from the pelvis, the feet's support and the capture point's margin inside
//! it (docs/cassie.md, "The support term"), with an optional push.
//!
//! `cargo xtask example stance_trace runs/R/policy.json [IMPULSE@STEP] [SEED] [EVERY]`,
//! e.g. `... policy.json 10@200`: a 10 N s forward push at control step 200 of the episode
//! reset from seed 0, a row every 50 steps (the default). The policy's mean action on the
//! built-in model (whatever model or reward options the policy was trained with); its action
//! count picks the action space. A run's `checkpoint.json` (a run still training) works as
//! well as its `policy.json`.

use std::io::Write;

use cassie_rl::core::{Env, Policy};
use cassie_rl::envs::cassie::{CassieActionSpace, CassieStand, Push};
use cassie_rl::runner::EnvCatalog;
use cassie_rl::runner::run_dir::load_policy;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: stance_trace POLICY.json [IMPULSE@STEP] [SEED] [EVERY]";
    let path = args.first().ok_or(usage)?;
    let push = match args.get(1).map(String::as_str) {
        None | Some("none") => None,
        Some(text) => {
            let (impulse, at) = text.split_once('@').ok_or(usage)?;
            Some(Push {
                impulse: impulse.parse()?,
                at_step: at.parse()?,
            })
        }
    };
    let seed: u64 = args.get(2).map_or(Ok(0), |s| s.parse())?;
    let every: usize = args.get(3).map_or(Ok(50), |s| s.parse())?;
    if every == 0 {
        return Err("EVERY must be positive".into());
    }

    let (policy, _) = load_policy(&EnvCatalog::builtin(), path.as_ref())?;
    let kind = match (policy.observation_dim(), policy.action_dim()) {
        (18, 6) => CassieActionSpace::Torque,
        (18, 7) => CassieActionSpace::OperationalSpace,
        (o, a) => {
            return Err(format!(
                "{path}: {o} observations, {a} actions: not a cassie-stand policy"
            )
            .into());
        }
    };
    let mut env = CassieStand::new(kind)?;
    env.set_push(push)?;
    let mut observation = env.reset(Some(seed));
    // Rows go out as they come; a reader that stops early (`| head`) ends the trace quietly.
    let mut out = std::io::stdout().lock();
    let quiet_on_closed = |result: std::io::Result<()>| match result {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(false),
        other => other.map(|()| true),
    };
    if !quiet_on_closed(writeln!(
        out,
        "step  height  pitch  left_x  right_x  support_back  support_front  capture_x  margin"
    ))? {
        return Ok(());
    }
    for step in 0.. {
        let action = policy.deterministic_action(&observation);
        let outcome = env.step(&action)?;
        let done = outcome.terminated || outcome.truncated;
        if step % every == 0 || done {
            // Offsets from the pelvis, as the policy sees its feet.
            let q = env.qpos();
            let [left, right] = env.foot_positions().map(|[x, _]| x - q[0]);
            let [back, front] = env
                .support_interval()
                .map_or([f64::NAN; 2], |ends| ends.map(|x| x - q[0]));
            let row = writeln!(
                out,
                "{step:4}  {:6.3}  {:5.2}  {left:6.3}  {right:7.3}  {back:12.3}  {front:13.3}  {:9.3}  {:6.3}",
                q[1],
                q[2],
                env.capture_point_x() - q[0],
                env.support_margin()
            );
            if !quiet_on_closed(row)? {
                return Ok(());
            }
        }
        if done {
            let end = if outcome.terminated { "fell" } else { "stood" };
            quiet_on_closed(writeln!(out, "{end} after {} steps", step + 1))?;
            break;
        }
        observation = outcome.observation;
    }
    Ok(())
}
