//! The hardware loop over the UDP protocol on 127.0.0.1: the controller's `LoopRunner` with
//! `UdpHandIo` against the simulated hand `UdpPlant`, ticked in lockstep (no sleeping, so the
//! test is fast and deterministic in its work; the sockets, datagrams, losses and delays are
//! real). Bounded in count; binds to 127.0.0.1 only.

use sinew::ForHand;
use std::net::{SocketAddr, UdpSocket};

use sinew::control::{
    ControllerConfig, DriveStiffness, Fault, HandController, LawKind, Measurement, Setpoint,
};
use sinew::hardware::{HandIo, LoopRunner, Sample};
use sinew::scenario::GainInputs;
use sinew::udp::{
    self, MAX_DATAGRAM, UdpHandIo, encode_command, encode_measurement, measurement_size,
};
use sinew::udp_plant::{NetworkFaults, UdpPlant};
use sinew::urdf::Hand;

const PERIOD: f64 = 1e-3;

fn loopback() -> SocketAddr {
    "127.0.0.1:0".parse().unwrap()
}

fn configs(hand: &Hand) -> Vec<ControllerConfig> {
    hand.fingers()
        .iter()
        .map(|f| {
            GainInputs::of_finger(f, DriveStiffness::Integrating, PERIOD, true)
                .controller_config(f.map(), f.bounds(), LawKind::JointSpace)
                .unwrap()
        })
        .collect()
}

/// The controller and the plant of `hand`, connected.
fn connect(hand: &Hand, faults: NetworkFaults) -> (LoopRunner, UdpHandIo, UdpPlant) {
    let joints: Vec<usize> = hand.fingers().iter().map(|f| f.joints().len()).collect();
    let mut io = UdpHandIo::new(loopback(), loopback(), joints).unwrap();
    let plant = UdpPlant::new(hand, PERIOD, loopback(), io.local_addr().unwrap(), faults).unwrap();
    io.set_peer(plant.local_addr().unwrap());
    let controller = HandController::for_hand(hand, &configs(hand)).unwrap();
    (LoopRunner::new(controller, PERIOD).unwrap(), io, plant)
}

/// Receives what is in flight on the loopback (datagrams arrive within microseconds).
fn settle() {
    std::thread::sleep(std::time::Duration::from_micros(50));
}

const SHIPPED: [&str; 7] = [
    "robonaut2/hand.urdf",
    "examples/planar_2dof.urdf",
    "examples/balanced_3dof.urdf",
    "examples/thumb_4dof.urdf",
    "examples/gripper_3finger.urdf",
    "examples/guided_3dof.urdf",
    "grasp/hand.urdf",
];

#[test]
fn every_shipped_hand_survives_loss_and_delay_and_reaches_its_step() {
    for path in SHIPPED {
        let hand =
            Hand::from_file(format!("{}/../hands/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let faults = NetworkFaults {
            loss: 0.1,
            max_delay: 3e-3,
            seed: 11,
        };
        let (mut runner, mut io, mut plant) = connect(&hand, faults);
        let targets: Vec<Setpoint> = hand
            .fingers()
            .iter()
            .map(|f| {
                let q: Vec<f64> = f
                    .joint_limits()
                    .iter()
                    .map(|[lo, hi]| lo + 0.3 * (hi - lo))
                    .collect();
                Setpoint::position(&q).unwrap()
            })
            .collect();
        let mut setpoints: Vec<Setpoint> = hand
            .fingers()
            .iter()
            .map(|f| Setpoint::zeroed(f.joints().len()))
            .collect();
        let (mut lowest, mut highest) = (f64::INFINITY, 0.0f64);
        for k in 0..1600 {
            if k == 100 {
                setpoints.clone_from(&targets);
            }
            if k == 1000 {
                // The network recovers: packets flow again.
                plant.set_faults(0.0, 0.0).unwrap();
            }
            plant.tick().unwrap();
            settle();
            runner.tick(&mut io, &setpoints).unwrap();
            settle();
            for (i, f) in hand.fingers().iter().enumerate() {
                let b = f.bounds();
                let m = f.joints().len() + 1;
                for &t in &plant.true_tensions(i)[..m] {
                    lowest = lowest.min(t / b.f_min());
                    highest = highest.max(t / b.f_max());
                }
            }
        }
        let s = runner.stats();
        assert_eq!(s.ticks, 1600, "{path}");
        assert_eq!(s.ticks, s.ticks_on_time + s.missed_deadlines, "{path}");
        assert!(s.lost_packets > 0, "{path}: 10 % loss lost nothing");
        assert!(plant.dropped() > 0, "{path}");
        assert!(
            lowest >= 0.5 && highest <= 1.1,
            "{path}: true tensions from {lowest:.3} f_min to {highest:.3} f_max"
        );
        for (i, f) in hand.fingers().iter().enumerate() {
            let q = &plant.sim().fingers()[i].state().q;
            for (j, target) in targets[i].q_d[..f.joints().len()].iter().enumerate() {
                assert!(
                    (q[j] - target).abs() < 0.1,
                    "{path}, finger `{}`, joint {j}: {:.3} rad, target {target:.3}",
                    f.name(),
                    q[j]
                );
            }
        }
    }
}

/// A HandIo that hands out a scripted list of samples, one list per read.
struct Scripted {
    reads: Vec<Vec<Option<Sample>>>,
    writes: usize,
}

impl HandIo for Scripted {
    type Error = std::io::Error;
    fn read(&mut self, samples: &mut [Option<Sample>]) -> std::io::Result<()> {
        if !self.reads.is_empty() {
            let next = self.reads.remove(0);
            samples.copy_from_slice(&next);
        }
        Ok(())
    }
    fn write(&mut self, _: u64, _: &[sinew::control::Command]) -> std::io::Result<()> {
        self.writes += 1;
        Ok(())
    }
}

#[test]
fn a_repeated_or_reordered_measurement_is_never_applied_twice() {
    let hand = Hand::from_file(format!(
        "{}/../hands/examples/planar_2dof.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let controller = HandController::for_hand(&hand, &configs(&hand)).unwrap();
    let mut runner = LoopRunner::new(controller, PERIOD).unwrap();
    let mut m = Measurement::zeroed(2);
    m.f[..3].fill(20.0);
    let sample = |seq| {
        Some(Sample {
            seq,
            applied: 0,
            measurement: m,
        })
    };
    let mut io = Scripted {
        reads: vec![
            vec![sample(5)],
            vec![sample(5)], // duplicated
            vec![sample(3)], // reordered (older)
            vec![None],      // lost
            vec![sample(6)], // fresh: resumes
        ],
        writes: 0,
    };
    let sp = [Setpoint::position(&[0.2, 0.3]).unwrap()];
    let mut faults = Vec::new();
    for _ in 0..5 {
        runner.tick(&mut io, &sp).unwrap();
        faults.push(runner.commands()[0].fault());
    }
    assert_eq!(faults[0], None);
    assert_eq!(faults[1], Some(Fault::NoMeasurement { ticks: 1 }));
    assert_eq!(faults[2], Some(Fault::NoMeasurement { ticks: 2 }));
    assert_eq!(faults[3], Some(Fault::NoMeasurement { ticks: 3 }));
    assert_eq!(faults[4], None);
    let s = runner.stats();
    assert_eq!((s.stale_packets, s.lost_packets, io.writes), (2, 3, 5));
    // The controller saw two measurements: its fault counters count the three holds.
    let ctrl = runner.controller().finger(0).unwrap();
    assert_eq!((ctrl.fault_events(), ctrl.fault_ticks()), (1, 3));

    // The plant likewise ignores a command whose sequence number is not new.
    let (_, _, mut plant) = connect(&hand, NetworkFaults::default());
    let sender = UdpSocket::bind(loopback()).unwrap();
    let to = plant.local_addr().unwrap();
    let mut buf = [0u8; MAX_DATAGRAM];
    let mut cmd = sinew::control::Command::zeroed(2);
    let first = *runner.commands().first().unwrap();
    for (seq, c) in [(9u64, first), (4, cmd)] {
        cmd = c;
        let len = encode_command(&mut buf, 0, seq, &cmd);
        sender.send_to(&buf[..len], to).unwrap();
        settle();
        plant.tick().unwrap();
    }
    assert_eq!(plant.last_command(0), 9);
}

/// The hardware loop takes the hand file's `gauge_offset`s out of the hand's readings: a
/// runner built from a file with offsets, given the raw readings, commands exactly what a
/// runner from the file without them commands when given the readings less the offsets (and
/// not what it commands given the raw readings).
#[test]
fn the_hardware_loop_subtracts_the_files_gauge_offsets() {
    let path = format!(
        "{}/../hands/examples/planar_2dof.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let nominal = Hand::from_str(&text, "planar_2dof.urdf").unwrap();
    let offsets = [0.75, -0.5, 1.0];
    let named: Vec<(String, f64)> = (nominal.fingers()[0].tendons().iter().zip(offsets))
        .map(|(t, o)| (t.name().to_string(), o))
        .collect();
    let offset_text = crate::closed_loop_hands::with_gauge_offsets(&text, &named);
    let offset = Hand::from_str(&offset_text, "planar_2dof.urdf").unwrap();
    let runner_of = |hand: &Hand| {
        LoopRunner::new(
            HandController::for_hand(hand, &configs(hand)).unwrap(),
            PERIOD,
        )
        .unwrap()
    };
    let (mut with, mut without, mut raw) =
        (runner_of(&offset), runner_of(&nominal), runner_of(&nominal));
    assert_eq!(with.controller().gauge_offsets(0).unwrap()[..3], offsets);
    let sp = [Setpoint::position(&[0.2, 0.3]).unwrap()];
    let script = |less: [f64; 3]| {
        let reads = (1..=30u64)
            .map(|seq| {
                let mut m = Measurement::zeroed(2);
                m.q[0] = 0.01 * seq as f64;
                for k in 0..3 {
                    m.f[k] = 20.0 + 0.3 * k as f64 + 0.1 * seq as f64 - less[k];
                }
                vec![Some(Sample {
                    seq,
                    applied: 0,
                    measurement: m,
                })]
            })
            .collect();
        Scripted { reads, writes: 0 }
    };
    let (mut io_with, mut io_without, mut io_raw) =
        (script([0.0; 3]), script(offsets), script([0.0; 3]));
    let mut differs = false;
    for _ in 0..30 {
        with.tick(&mut io_with, &sp).unwrap();
        without.tick(&mut io_without, &sp).unwrap();
        raw.tick(&mut io_raw, &sp).unwrap();
        let (a, b, c) = (with.commands()[0], without.commands()[0], raw.commands()[0]);
        assert_eq!(a.fault(), None);
        for (x, y) in a.x_d().iter().zip(b.x_d()) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{a:?} vs {b:?}");
        }
        differs |= a
            .x_d()
            .iter()
            .zip(c.x_d())
            .any(|(x, y)| (x - y).abs() > 1e-9);
    }
    assert!(differs, "the offsets changed nothing");
}

#[test]
fn garbage_datagrams_are_counted_and_ignored() {
    let mut io = UdpHandIo::new(loopback(), loopback(), vec![2]).unwrap();
    let to = io.local_addr().unwrap();
    let sender = UdpSocket::bind(loopback()).unwrap();
    let mut good = [0u8; MAX_DATAGRAM];
    let mut m = Measurement::zeroed(2);
    m.f[..3].fill(10.0);
    let len = encode_measurement(
        &mut good,
        0,
        &Sample {
            seq: 1,
            applied: 0,
            measurement: m,
        },
    );
    assert_eq!(len, measurement_size(2));
    let mut wrong_version = good;
    wrong_version[4] = 9;
    let mut nan = good;
    nan[udp::HEADER..udp::HEADER + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    let mut other_finger = good;
    other_finger[6] = 3;
    for bad in [
        &good[..len - 1],
        &wrong_version[..len],
        &nan[..len],
        &other_finger[..len],
        b"hello",
    ] {
        sender.send_to(bad, to).unwrap();
    }
    sender.send_to(&good[..len], to).unwrap();
    settle();
    let mut samples = [None];
    for _ in 0..20 {
        io.read(&mut samples).unwrap();
        if io.garbage() + io.received() >= 6 {
            break;
        }
        settle();
    }
    assert_eq!((io.garbage(), io.received()), (5, 1));
    assert_eq!(samples[0].map(|s| s.seq), Some(1));
}

#[test]
fn a_loop_tick_over_udp_allocates_nothing() {
    let hand = Hand::from_file(format!(
        "{}/../hands/examples/guided_3dof.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let (mut runner, mut io, mut plant) = connect(
        &hand,
        NetworkFaults {
            loss: 0.2,
            max_delay: 0.0,
            seed: 3,
        },
    );
    // With gauge offsets (the per-tick correction on the path).
    (runner.controller_mut())
        .set_gauge_offsets(0, &[0.5, -0.25, 0.75, 0.1])
        .unwrap();
    let sp = [Setpoint::position(&[0.2, 0.3, 0.2]).unwrap()];
    for _ in 0..20 {
        plant.tick().unwrap();
        settle();
        runner.tick(&mut io, &sp).unwrap();
    }
    let mut total = 0;
    for _ in 0..200 {
        plant.tick().unwrap();
        settle();
        let (r, allocs) = crate::alloc_counter::count(|| runner.tick(&mut io, &sp));
        r.unwrap();
        total += allocs;
    }
    assert_eq!(total, 0);
    assert!(runner.stats().lost_packets > 0 && io.received() > 100);
}
