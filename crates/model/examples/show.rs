//! Prints a model's mass matrix, forcing and reactions (a development aid):
//! `cargo run -p lagrange-model --example show -- examples/cart_pendulum.lag`
fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/cart_pendulum.lag".into());
    let mut f = match model::load(&path) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{:?}", miette::Report::new(e));
            std::process::exit(2);
        }
    };
    let d = mech::derive(&mut f.model).expect("derives");
    let cx = &mut f.model.cx;
    println!("T = {}", cx.to_plain(d.kinetic_energy));
    println!("V = {}", cx.to_plain(d.potential_energy));
    for (i, row) in d.mass_matrix.iter().enumerate() {
        let r: Vec<String> = row.iter().map(|&e| cx.to_plain(e)).collect();
        println!("M[{i}] = {r:?}   f[{i}] = {}", cx.to_plain(d.forcing[i]));
    }
    for r in &d.reactions {
        println!(
            "R[{}] = ({}, {})",
            r.joint,
            cx.to_plain(r.force[0]),
            cx.to_plain(r.force[1])
        );
    }
    for fr in &d.frictions {
        println!("N = {}", cx.to_plain(fr.normal));
        if let Some(h) = &fr.holding {
            println!("tau_hold = {}", cx.to_plain(h.moment));
        }
    }
    let rep = mech::check(
        &mut f.model,
        &d,
        &mech::CheckOptions {
            samples: 8,
            ..Default::default()
        },
    );
    for e in &rep.equations {
        println!(
            "check {}: {} ({})",
            e.coordinate,
            e.agrees,
            f.model.cx.to_plain(e.difference)
        );
    }
    println!(
        "symmetric {:?} pd {:?}",
        rep.symmetric, rep.positive_definite
    );
}
