//! Prints the slosh parameters, the modes of both planes and a short brake-in-turn run of
//! the default tanker.
//!
//! ```text
//! cargo run --release -p slosh-core --example pendulum
//! ```
use slosh_core::{
    Cargo, Channel, Excitation, Preset, Simulator, SolverSettings, TankerModel,
    lagged_amplification_factors,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (vehicle, tank) = Preset::Default.params();
    for cargo in [Cargo::Sloshing, Cargo::Rigid] {
        let model = TankerModel::new(&vehicle, &tank, cargo)?;
        println!("{} cargo: {:#?}", cargo.as_str(), model.slosh);
        let (roll, pitch) = model.linear_planes();
        for (name, plane) in [("roll", roll), ("pitch", pitch)] {
            for m in plane.modes() {
                println!(
                    "  {name} mode {:.4} Hz, zeta {:.4}",
                    m.frequency, m.damping_ratio
                );
            }
        }
        let (r, p) = lagged_amplification_factors(&model, 0.005);
        println!("  lagged amplification at 5 ms: roll {r:.4}, pitch {p:.4}");
        // 1 m/s^2 lateral from t = 1 s, braking 3.5 m/s^2 from 2 s to 4.38 s, 10 s in all.
        let dt = 0.005;
        let a_roll: Vec<f64> = (0..=2000)
            .map(|n| if n as f64 * dt >= 1.0 { 1.0 } else { 0.0 })
            .collect();
        let a_pitch: Vec<f64> = (0..=2000)
            .map(|n| {
                let t = n as f64 * dt;
                if (2.0..4.38).contains(&t) { 3.5 } else { 0.0 }
            })
            .collect();
        let sim = Simulator::new(&model, SolverSettings::default())?;
        let exc = Excitation {
            dt,
            roll: Channel::smooth(&a_roll),
            pitch: Channel::smooth(&a_pitch),
        };
        let m = sim.run(&exc, &mut ())?;
        println!("  run: {m:#?}");
    }
    Ok(())
}
