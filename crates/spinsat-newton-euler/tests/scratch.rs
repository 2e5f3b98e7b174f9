mod common;
use spinsat_newton_euler::*;
use spinsat_scenario::*;
#[test]
fn scratch() {
    let s = Scenario::paper();
    for name in ["unfold-te0.01", "unfold-te0.4"] {
        let case = s.case(name).unwrap();
        for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
            let t0 = std::time::Instant::now();
            let (tr, st) = simulate_with_stats(&s, case, model, &Settings::default()).unwrap();
            let el = t0.elapsed();
            let inert = common::inertias(&s, case.model);
            let (p0, h0, e0) = common::momenta(&inert, &tr.samples[0]);
            let mut dh: f64 = 0.0;
            let mut dp: f64 = 0.0;
            let mut rise: f64 = 0.0;
            let mut emin = f64::INFINITY;
            for smp in &tr.samples {
                let (p, h, e) = common::momenta(&inert, smp);
                let et = e + smp.e_spring_j;
                dh = dh.max((h - h0).norm() / h0.norm());
                dp = dp.max((p - p0).norm());
                emin = emin.min(et);
                rise = rise.max(et - emin);
            }
            let last = tr.samples.last().unwrap();
            println!(
                "{name} {model:?}: {:?} steps {} evals {} rej {} | dH {dh:.3e} dP {dp:.3e} rise {:.3e} E0 {:.4} | w_end {:?} alpha {:?}",
                el,
                st.steps,
                st.evals,
                st.rejected,
                rise / (e0 + tr.samples[0].e_spring_j),
                e0,
                last.bodies[0].w_rad_s.as_slice(),
                last.hinges.iter().map(|h| h.alpha_rad).collect::<Vec<_>>()
            );
        }
    }
}
#[test]
fn scratch_e() {
    let s = Scenario::paper();
    for name in ["expand-te0.01", "expand-te0.08"] {
        let case = s.case(name).unwrap();
        for model in [Model::Coupled, Model::Paper, Model::FreeFlight] {
            let t0 = std::time::Instant::now();
            let (tr, st) = simulate_with_stats(&s, case, model, &Settings::default()).unwrap();
            let el = t0.elapsed();
            let inert = common::inertias(&s, case.model);
            let (p0, h0, e0) = common::momenta(&inert, &tr.samples[0]);
            let mut dh: f64 = 0.0;
            let mut dp: f64 = 0.0;
            let mut rise: f64 = 0.0;
            let mut emin = f64::INFINITY;
            let mut fmax: f64 = 0.0;
            for smp in &tr.samples {
                let (p, h, e) = common::momenta(&inert, smp);
                let et = e + smp.e_spring_j;
                dh = dh.max((h - h0).norm() / h0.norm());
                dp = dp.max((p - p0).norm());
                emin = emin.min(et);
                rise = rise.max(et - emin);
                fmax = fmax.max(smp.fd_n.norm());
            }
            let last = tr.samples.last().unwrap();
            println!(
                "{name} {model:?}: {:?} rows {} steps {} evals {} rej {} events {} | dH {dh:.3e} dP {dp:.3e} rise {:.3e} | Fmax {fmax:.3e} w_end {:?}",
                el,
                tr.samples.len(),
                st.steps,
                st.evals,
                st.rejected,
                st.events,
                rise / (e0 + tr.samples[0].e_spring_j),
                last.bodies[0].w_rad_s.as_slice()
            );
        }
    }
}
