//! The seed system (lecture 14, case a) derived with the symbolic core alone:
//! a cart X on a spring carrying a uniform rod θ. Prints T, V and both Lagrange
//! equations. `cargo run -p lagrange-sym --example cart_pendulum`

use sym::Context;

fn main() -> Result<(), sym::ParseError> {
    let mut cx = Context::new();
    let x = cx.coordinate("X");
    let theta = cx.coordinate("theta");
    let xg = cx.parse("X + l/2*sin(theta)")?;
    let yg = cx.parse("-l/2*cos(theta)")?;
    let vx = cx.time_derivative(xg);
    let vy = cx.time_derivative(yg);
    let v2 = {
        let a = cx.powi(vx, 2);
        let b = cx.powi(vy, 2);
        cx.add2(a, b)
    };
    let rod_translation = {
        let half_m = cx.parse("m/2")?;
        cx.mul2(half_m, v2)
    };
    let rest = cx.parse("M/2*X_dot^2 + m*l^2/24*theta_dot^2")?;
    let t = cx.add2(rod_translation, rest);
    let t = cx.simplify(t);
    let v = cx.parse("k*X^2/2 + w*(-l/2*cos(theta))")?;
    let lagrangian = cx.sub(t, v);
    println!("T = {}", cx.to_unicode(t));
    println!("V = {}", cx.to_unicode(v));
    for q in [x, theta] {
        let qs = cx.as_symbol(q).expect("coordinate");
        let qd = cx.time_derivative(q);
        let qds = cx.as_symbol(qd).expect("velocity");
        let p = cx.diff(lagrangian, qds);
        let dp = cx.time_derivative(p);
        let dq = cx.diff(lagrangian, qs);
        let eq = cx.sub(dp, dq);
        let eq = cx.display_form(eq);
        println!("{}:  {} = 0", cx.symbol(qs).name, cx.to_unicode(eq));
    }
    Ok(())
}
