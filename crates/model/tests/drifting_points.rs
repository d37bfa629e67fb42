//! A point "on" a body must move with it (issues 23, 24): its place in the
//! body's axes, Rᵀ(r_P − r_G), may not change with the coordinates or time.
//! Written as where it is now, the top of a rolling disk at (x, 0) is no point of
//! the disk: the virtual work gives Q_th = 0, Newton–Euler F·r (by hand: the
//! material point's velocity is ẋ − r θ̇ along x), and `check` used to DIFFER.

const DISK: &str = "parameter m = 1\nparameter r = 0.5\nparameter F = 2
coordinate x
coordinate th
body disk mass m inertia m*r^2/2 angle th at (x, r)
point cp on disk at (x, 0)
force (F, 0) at cp
";

#[test]
fn a_point_that_does_not_turn_with_its_body_is_refused_at_its_place() {
    let err = model::read_model("disk.lag", DISK).unwrap_err();
    // line 7, column 21: the `(x, 0)` of `point cp on disk at (x, 0)`
    assert_eq!(
        err.one_line(),
        "disk.lag:7:21: point `cp` does not move with `disk`: its place in the body's axes, Rᵀ(r_P − r_G), changes with `th`"
    );
    let full = format!("{err:?}");
    assert!(full.contains("offset (…)"), "{full}");
}

#[test]
fn a_force_on_a_body_at_a_place_that_does_not_move_with_it_is_refused() {
    let text = DISK.replace(
        "point cp on disk at (x, 0)\nforce (F, 0) at cp",
        "force (F, 0) on disk at (x, 0)",
    );
    let err = model::read_model("disk.lag", &text).unwrap_err();
    assert_eq!(
        err.one_line(),
        "disk.lag:7:25: the force's point does not move with `disk`: its place in the body's axes, Rᵀ(r_P − r_G), changes with `th`"
    );
}

#[test]
fn a_place_moving_in_time_on_the_body_is_refused_too() {
    let text = "coordinate x\nparticle p mass 1 at (x, 0)\npoint a on p at (x + t, 0)\n";
    let err = model::read_model("p.lag", text).unwrap_err();
    assert_eq!(
        err.one_line(),
        "p.lag:3:17: point `a` does not move with `p`: its place in the body's axes, Rᵀ(r_P − r_G), changes with `t`"
    );
}

#[test]
fn the_same_place_written_through_the_angle_or_as_an_offset_is_a_point_of_the_disk() {
    // the contact point when th = 0, carried by the disk: r_G + R (0, −r) =
    // (x + r sin th, r − r cos th)
    for place in ["at (x + r*sin(th), r - r*cos(th))", "offset (0, -r, 0)"] {
        let text = DISK.replace("at (x, 0)", place);
        let mut f =
            model::read_model("disk.lag", &text).unwrap_or_else(|e| panic!("{place}: {e:?}"));
        let d = mech::derive(&mut f.model).unwrap();
        assert!(
            mech::check(&mut f.model, &d, &Default::default()).passed(),
            "{place}"
        );
        // by hand: ∂r_P/∂θ = (r cos θ, r sin θ), so Q_θ = F r cos θ; again by
        // Newton–Euler: ∂(ω × (r_P − r_G))/∂θ̇ = ẑ × (r sin θ, −r cos θ) = (r cos θ, r sin θ)
        let q = f.model.cx.to_plain(d.generalized_forces[1]);
        assert_eq!(q, "F*r*cos(th)", "{place}");
    }
}
