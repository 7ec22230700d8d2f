//! The controller and the hand in two processes, talking the UDP protocol of `sinew::udp` on
//! 127.0.0.1 at 1 kHz, as a controller and a real hand would (`docs/hardware.md`).
//!
//! This process runs the hand controller (the joint-space law in stiffness mode, gains
//! derived from the hand file alone) in a fixed-period loop ([`sinew::hardware::LoopRunner`]);
//! a child process runs the plant (`sinew-sim` with the hand file's parameters,
//! [`sinew::udp_plant::UdpPlant`]), which drops a fraction of its measurement datagrams and
//! delays some. Every joint steps to 30 % of its range at 0.1 s.
//!
//! ```sh
//! cargo run --release -p sinew --example hardware_loop -- HAND [--seconds S] [--loss P] [--delay-ms D] [--json]
//! ```
//!
//! With `--json` it prints `{"ticks", "ticks_on_time", "missed_deadlines", "lost_packets",
//! "stale_packets", "garbage_packets", "latency_p50_us", "latency_p99_us", "latency_max_us",
//! "fingers": [{"name", "f_min_n", "f_max_n", "tension_min_n", "tension_max_n",
//! "tension_in_bounds_fraction", "final_error_rad"}]}`; the tensions are the plant's true
//! ones (finger side of each conduit), the band [0.9 f_min, 1.1 f_max] after the first 50 ms.

use sinew::ForHand;
use std::io::{BufRead, BufReader, Write};
use std::net::SocketAddr;
use std::process::{Command as Process, Stdio};
use std::time::{Duration, Instant};

use serde_json::json;
use sinew::control::{ControllerConfig, DriveStiffness, HandController, LawKind, Setpoint};
use sinew::hardware::{HandIo, LoopRunner};
use sinew::scenario::GainInputs;
use sinew::udp::UdpHandIo;
use sinew::udp_plant::{NetworkFaults, UdpPlant};
use sinew::urdf::Hand;

/// Control period, s (1 kHz).
const PERIOD: f64 = 1e-3;
/// When every joint steps, s.
const STEP_AT: f64 = 0.1;
/// The step's target, as a fraction of each joint's range.
const STEP_FRACTION: f64 = 0.3;

struct Args {
    hand: String,
    seconds: f64,
    loss: f64,
    delay_ms: f64,
    json: bool,
    plant: Option<SocketAddr>,
}

fn parse() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let mut a = Args {
        hand: String::new(),
        seconds: 2.0,
        loss: 0.0,
        delay_ms: 0.0,
        json: false,
        plant: None,
    };
    let number = |name: &str, v: Option<String>, lo: f64, hi: f64| -> Result<f64, String> {
        let v = v.ok_or_else(|| format!("{name} needs a value"))?;
        match v.parse::<f64>() {
            Ok(x) if (lo..=hi).contains(&x) => Ok(x),
            _ => Err(format!("{name} {v}: expected a number in [{lo}, {hi}]")),
        }
    };
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--seconds" => a.seconds = number("--seconds", it.next(), 0.2, 600.0)?,
            "--loss" => a.loss = number("--loss", it.next(), 0.0, 1.0)?,
            "--delay-ms" => a.delay_ms = number("--delay-ms", it.next(), 0.0, 100.0)?,
            "--json" => a.json = true,
            "--plant" => {
                let v = it.next().ok_or("--plant needs the controller's address")?;
                a.plant = Some(
                    v.parse()
                        .map_err(|_| format!("--plant {v}: not an address"))?,
                );
            }
            s if s.starts_with("--") => return Err(format!("unknown option {s}")),
            s if a.hand.is_empty() => a.hand = s.to_owned(),
            s => return Err(format!("unexpected argument {s} (one hand file only)")),
        }
    }
    if a.hand.is_empty() {
        return Err(
            "usage: hardware_loop HAND [--seconds S] [--loss P] [--delay-ms D] [--json]".into(),
        );
    }
    Ok(a)
}

/// Every joint's step target: 30 % of its range.
fn targets(hand: &Hand) -> Vec<Vec<f64>> {
    hand.fingers()
        .iter()
        .map(|f| {
            f.joint_limits()
                .iter()
                .map(|[lo, hi]| lo + STEP_FRACTION * (hi - lo))
                .collect()
        })
        .collect()
}

/// The child: the simulated hand, until the controller stops sending or the time is up.
fn run_plant(a: &Args, hand: &Hand, controller: SocketAddr) -> Result<(), String> {
    let faults = NetworkFaults {
        loss: a.loss,
        max_delay: a.delay_ms * 1e-3,
        seed: 7,
    };
    let local: SocketAddr = "127.0.0.1:0".parse().map_err(|e| format!("{e}"))?;
    let mut plant =
        UdpPlant::new(hand, PERIOD, local, controller, faults).map_err(|e| e.to_string())?;
    println!("{}", plant.local_addr().map_err(|e| e.to_string())?);
    std::io::stdout().flush().ok();
    let targets = targets(hand);
    let fingers = hand.fingers().len();
    let mut lo = vec![f64::INFINITY; fingers];
    let mut hi = vec![0.0f64; fingers];
    let (mut inside, mut counted) = (vec![0u64; fingers], 0u64);
    let ticks = ((a.seconds + 0.3) / PERIOD).round() as u64;
    let mut next = Instant::now();
    for k in 0..ticks {
        plant.tick().map_err(|e| e.to_string())?;
        let t = k as f64 * PERIOD;
        if t >= 0.05 && t <= a.seconds {
            counted += 1;
            for (i, f) in hand.fingers().iter().enumerate() {
                let m = f.joints().len() + 1;
                let tensions = plant.true_tensions(i);
                let b = f.bounds();
                let mut ok = true;
                for &x in &tensions[..m] {
                    lo[i] = lo[i].min(x);
                    hi[i] = hi[i].max(x);
                    ok &= x >= 0.9 * b.f_min() && x <= 1.1 * b.f_max();
                }
                inside[i] += u64::from(ok);
            }
        }
        next += Duration::from_secs_f64(PERIOD);
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else {
            next = now;
        }
    }
    let report: Vec<_> = hand
        .fingers()
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let q = &plant.sim().fingers()[i].state().q;
            let error = targets[i]
                .iter()
                .enumerate()
                .map(|(j, g)| (g - q[j]).abs())
                .fold(0.0, f64::max);
            json!({
                "name": f.name(),
                "f_min_n": f.bounds().f_min(),
                "f_max_n": f.bounds().f_max(),
                "tension_min_n": lo[i],
                "tension_max_n": hi[i],
                "tension_in_bounds_fraction": inside[i] as f64 / counted.max(1) as f64,
                "final_error_rad": error,
            })
        })
        .collect();
    println!(
        "{}",
        json!({ "fingers": report, "garbage_commands": plant.garbage() })
    );
    Ok(())
}

/// Each finger's default controller (the joint-space law), from the hand file alone.
fn configs(hand: &Hand) -> Result<Vec<ControllerConfig>, String> {
    hand.fingers()
        .iter()
        .map(|f| {
            GainInputs::of_finger(f, DriveStiffness::Integrating, PERIOD, true)
                .controller_config(f.map(), f.bounds(), LawKind::JointSpace)
                .map_err(|e| format!("finger `{}`: {e}", f.name()))
        })
        .collect()
}

fn run(a: &Args) -> Result<(), String> {
    let hand = Hand::from_file(&a.hand).map_err(|e| e.to_string())?;
    if let Some(controller) = a.plant {
        return run_plant(a, &hand, controller);
    }
    let controller =
        HandController::for_hand(&hand, &configs(&hand)?).map_err(|e| e.to_string())?;
    let joints: Vec<usize> = hand.fingers().iter().map(|f| f.joints().len()).collect();
    let local: SocketAddr = "127.0.0.1:0".parse().map_err(|e| format!("{e}"))?;
    let mut io = UdpHandIo::new(local, local, joints.clone()).map_err(|e| e.to_string())?;
    let me = io.local_addr().map_err(|e| e.to_string())?;
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut child = Process::new(exe)
        .arg(&a.hand)
        .args(["--plant", &me.to_string()])
        .args(["--seconds", &a.seconds.to_string()])
        .args(["--loss", &a.loss.to_string()])
        .args(["--delay-ms", &a.delay_ms.to_string()])
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("starting the plant process: {e}"))?;
    let mut lines = BufReader::new(child.stdout.take().ok_or("no plant output")?).lines();
    let peer: SocketAddr = lines
        .next()
        .ok_or("the plant process said nothing")?
        .map_err(|e| e.to_string())?
        .parse()
        .map_err(|_| "the plant process did not give its address")?;
    io.set_peer(peer);
    let mut runner = LoopRunner::new(controller, PERIOD).map_err(|e| e.to_string())?;
    let targets = targets(&hand);
    let mut setpoints: Vec<Setpoint> = joints.iter().map(|&n| Setpoint::zeroed(n)).collect();
    let ticks = (a.seconds / PERIOD).round() as u64;
    runner
        .run(&mut io, ticks, &mut setpoints, |k, sp| {
            if k as f64 * PERIOD >= STEP_AT {
                for (s, t) in sp.iter_mut().zip(&targets) {
                    if let Ok(p) = Setpoint::position(t) {
                        *s = p;
                    }
                }
            }
        })
        .map_err(|e| e.to_string())?;
    // Keep answering until the plant reports (it runs a little longer than we do).
    let plant_report = loop {
        let mut samples = vec![None; hand.fingers().len()];
        io.read(&mut samples).ok();
        if let Some(line) = lines.next() {
            break line.map_err(|e| e.to_string())?;
        }
    };
    child.wait().ok();
    let plant: serde_json::Value =
        serde_json::from_str(&plant_report).map_err(|e| format!("plant report: {e}"))?;
    let s = runner.stats();
    let out = json!({
        "ticks": s.ticks,
        "ticks_on_time": s.ticks_on_time,
        "missed_deadlines": s.missed_deadlines,
        "lost_packets": s.lost_packets,
        "stale_packets": s.stale_packets,
        "garbage_packets": io.garbage(),
        "latency_p50_us": s.latency_quantile_us(0.5),
        "latency_p99_us": s.latency_quantile_us(0.99),
        "latency_max_us": s.latency_max_us(),
        "fingers": plant["fingers"],
    });
    if a.json {
        println!("{out}");
    } else {
        println!(
            "{}",
            serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?
        );
    }
    Ok(())
}

fn main() {
    let result = parse().and_then(|a| run(&a));
    if let Err(e) = result {
        eprintln!("hardware_loop: {e}");
        std::process::exit(2);
    }
}
