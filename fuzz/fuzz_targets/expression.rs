//! The expression parser and builder on arbitrary text: never a panic, never a
//! stack overflow; what parses simplifies within a budget, and prints back to
//! text that parses to the same node.
#![no_main]

use libfuzzer_sys::fuzz_target;

/// Do the numbers of `e` print as literals the parser takes (within double
/// precision, the literal length and the exponent limit)? Exact arithmetic on
/// the input can leave them: `(x^41)^41` is `x^1681`, past `sym::MAX_EXPONENT`.
fn literals_read_back(cx: &sym::Context, e: sym::Id) -> bool {
    let mut stack = vec![e];
    while let Some(x) = stack.pop() {
        if let sym::Node::Num(q) = cx.node(x) {
            let v = q.to_f64();
            let (p, r) = q.numer_denom();
            let digits = p.to_string().len().max(r.to_string().len());
            // `p/q` prints as two literals, each of which must be a double
            let finite = v.is_finite() && (q.is_zero() || v.abs() >= f64::MIN_POSITIVE);
            if !finite || digits > 308 {
                return false;
            }
        }
        if let sym::Node::Pow(_, q) = cx.node(x) {
            let (p, r) = q.numer_denom();
            let small = |v: String| {
                let digits = v.trim_start_matches('-');
                digits.parse::<i64>().is_ok_and(|v| v <= sym::MAX_EXPONENT)
            };
            if !(small(p.to_string()) && small(r.to_string())) {
                return false;
            }
        }
        stack.extend(cx.children(x));
    }
    true
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut cx = sym::Context::new();
    cx.set_budget(sym::Budget {
        max_nodes: 20_000,
        max_time: Some(std::time::Duration::from_secs(1)),
    });
    if let Ok(e) = cx.parse(text) {
        let s = cx.simplify(e);
        if cx.stop_reason().is_none() && literals_read_back(&cx, e) {
            let printed = cx.to_plain(e);
            let back = cx.parse(&printed).expect("printed text parses");
            assert_eq!(back, e, "{printed}");
        }
        let _ = cx.to_latex(s);
        let _ = cx.to_unicode(s);
    }
});
