use spinsat_rapier::*;
use spinsat_scenario::Scenario;
use std::time::Instant;

fn main() {
    let scenario = Scenario::paper();
    let args: Vec<String> = std::env::args().collect();
    let case = scenario.case(&args[1]).unwrap();
    let dt: f64 = args[2].parse().unwrap();
    let kind = if args.get(3).map(|s| s.as_str()) == Some("impulse") {
        JointKind::Impulse
    } else {
        JointKind::Multibody
    };
    let mut s = ReferenceSettings::single(dt);
    s.joints = kind;
    if let Some(r) = args.get(4) {
        s.expand_pulse_refinement = r.parse().unwrap();
    }
    let t0 = Instant::now();
    let r = simulate_detailed(&scenario, case, &s, &|_| {}).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let tr = &r.trajectory;
    let last = tr.samples.last().unwrap();
    println!(
        "rows {} steps {} wall {:.3}s",
        tr.samples.len(),
        r.steps,
        wall
    );
    println!(
        "final t {} sat w {:?}",
        last.t_s,
        last.bodies[0].w_rad_s.as_slice()
    );
    for h in &last.hinges {
        print!(" alpha {:.6e} adot {:.3e}", h.alpha_rad, h.alpha_dot_rad_s);
    }
    println!();
    for i in [0usize, 1, 2, 10, 100, 300, 500] {
        if let Some(s) = tr.samples.get(i) {
            println!(
                "t {:.5} fd {:?} md {:?} e {:.5}",
                s.t_s,
                s.fd_n.as_slice(),
                s.md_n_m.as_slice(),
                s.e_spring_j
            );
        }
    }
    for e in r.events.iter().take(40) {
        println!("{:?}", e);
    }
    for p in &r.pulses {
        println!("{:?}", p);
    }
}
