//! Every schedule's (w, c1, c2) at τ = 0, ½, 1 against the docs/swarm.md (schedules) formulas written out here,
//! and the preset table.

use swarmik::pso::{
    constriction_factor, preset, preset_names, preset_with_range, CoefficientLaw, InertiaLaw,
    MldiwVariant, Schedule,
};

const TAUS: [f64; 3] = [0.0, 0.5, 1.0];

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[test]
fn spso_constriction_matches_clerc_kennedy() {
    // χ = 2/|2 − φ − √(φ² − 4φ)| for φ = 4.1: √(16.81 − 16.4) = √0.41.
    let chi = 2.0 / (2.0f64 - 4.1 - 0.41f64.sqrt()).abs();
    assert!((chi - 0.729_844).abs() < 1e-6);
    let s = Schedule::spso();
    for tau in TAUS {
        let (w, c1, c2) = s.at(tau);
        assert!(close(w, chi));
        assert!(close(c1, chi * 2.05) && close(c2, chi * 2.05));
        assert!((w - 0.7298).abs() < 1e-4 && (c1 - 1.49618).abs() < 1e-5);
    }
    assert!(constriction_factor(4.0).is_none());
    assert!(constriction_factor(f64::NAN).is_none());
    assert!(Schedule::constriction(3.9).is_none());
}

#[test]
fn constant_law() {
    let s = Schedule::constant(1.1, 1.8, 2.4);
    for tau in TAUS {
        assert_eq!(s.at(tau), (1.1, 1.8, 2.4));
    }
}

#[test]
fn ldiw_nldiw_eq15() {
    let (ws, we) = (0.9, 0.4);
    let ldiw = InertiaLaw::Ldiw {
        w_start: ws,
        w_end: we,
    };
    let expect = [0.9, 0.65, 0.4];
    for (tau, e) in TAUS.iter().zip(expect) {
        assert!(close(ldiw.at(*tau), e), "LDIW at {tau}");
    }
    for n in [1.2, 3.0] {
        let law = InertiaLaw::Nldiw {
            w_start: ws,
            w_end: we,
            n,
        };
        for tau in TAUS {
            let e = we + (ws - we) * (1.0f64 - tau).powf(n);
            assert!(close(law.at(tau), e), "NLDIW({n}) at {tau}");
        }
    }
    // Eq. 15 with n_w = 3 on the paper range: 0.6 + 1.5·0.125 at τ = ½.
    let eq15 = InertiaLaw::Eq15 {
        w_start: 2.1,
        w_end: 0.6,
        n_w: 3.0,
    };
    for (tau, e) in TAUS.iter().zip([2.1, 0.7875, 0.6]) {
        assert!(close(eq15.at(*tau), e), "Eq15 at {tau}");
    }
}

#[test]
fn mldiw_knots() {
    // s(½) by hand from the spec's knots.
    let s_half = [
        (MldiwVariant::Mldiw1, 0.4 * 0.5 / 0.75),
        (MldiwVariant::Mldiw2, 1.0 - 0.4 * 0.5 / 0.75),
        (MldiwVariant::Mldiw3, 1.0 - 0.3 / 0.6),
        (MldiwVariant::Mldiw4, 0.8 - 0.6 * 0.5),
        (MldiwVariant::Mldiw5, 0.4 - 0.3 * 0.5),
    ];
    let (ws, we) = (2.1, 0.6);
    for (variant, s) in s_half {
        let law = InertiaLaw::Mldiw {
            variant,
            w_start: ws,
            w_end: we,
        };
        assert!(close(law.at(0.0), ws), "{variant:?} at 0");
        assert!(close(law.at(0.5), we + s * (ws - we)), "{variant:?} at ½");
        assert!(close(law.at(1.0), we), "{variant:?} at 1");
    }
    // MLDIW3's plateaus.
    let m3 = InertiaLaw::Mldiw {
        variant: MldiwVariant::Mldiw3,
        w_start: 0.9,
        w_end: 0.4,
    };
    assert!(close(m3.at(0.1), 0.9));
    assert!(close(m3.at(0.9), 0.4));
    assert!(close(m3.at(-1.0), 0.9) && close(m3.at(2.0), 0.4));
    // A custom law equal to MLDIW1.
    let custom = InertiaLaw::Piecewise {
        w_start: 0.9,
        w_end: 0.4,
        knots: vec![[0.0, 1.0], [0.25, 0.4], [1.0, 0.0]],
    };
    let m1 = InertiaLaw::Mldiw {
        variant: MldiwVariant::Mldiw1,
        w_start: 0.9,
        w_end: 0.4,
    };
    for tau in [0.0, 0.1, 0.25, 0.6, 1.0] {
        assert!(close(custom.at(tau), m1.at(tau)));
    }
}

#[test]
fn coefficient_laws() {
    let e = CoefficientLaw::eqs16_17();
    for tau in TAUS {
        let (c1, c2) = e.at(tau);
        assert!(close(c1, 2.24));
        assert!(close(c2, 1.8 + (3.9 - 1.8) * tau * tau), "Eq17 at {tau}");
    }
    let t = CoefficientLaw::tvac();
    for (tau, (a, b)) in TAUS.iter().zip([(2.5, 0.5), (1.5, 1.5), (0.5, 2.5)]) {
        let (c1, c2) = t.at(*tau);
        assert!(close(c1, a) && close(c2, b), "TVAC at {tau}");
    }
}

#[test]
fn preset_table() {
    let c = (2.05, 2.05);
    // (name, w at τ = ½ on 2.1 → 0.6, (c1, c2) at τ = ½)
    let half_c17 = (2.24, 1.8 + 2.1 * 0.25);
    let (ws, we) = (2.1, 0.6);
    let r = ws - we;
    let ldiw = we + r * 0.5;
    let n12 = we + r * 0.5f64.powf(1.2);
    let n3 = we + r * 0.125;
    let m5 = we + r * 0.25;
    let m3 = we + r * 0.5;
    let table = [
        ("pso1", ldiw, c),
        ("pso2", n12, c),
        ("pso3", n3, c),
        ("pso4", n3, (2.24, 2.24)),
        ("pso5", m5, c),
        ("pso6", m3, c),
        ("pso7", ldiw, (1.5, 1.5)),
        ("pso8", ldiw, half_c17),
        ("pso9", n12, half_c17),
        ("pso10", n3, half_c17),
        ("pso11", n3, half_c17),
        ("pso12", m5, half_c17),
        ("pso13", m3, half_c17),
        ("ldiw", ldiw, c),
        ("nldiw", n3, c),
        ("mldiw", m3, c),
        ("mu-nldiw", n3, c),
        ("mu-mldiw", m3, c),
    ];
    for (name, w, (c1, c2)) in table {
        let p = preset(name).expect(name);
        let (pw, pc1, pc2) = p.schedule.at(0.5);
        assert!(close(pw, w), "{name}: w = {pw}, want {w}");
        assert!(close(pc1, c1) && close(pc2, c2), "{name}: c = {pc1}, {pc2}");
        assert_eq!(p.mutation.is_some(), name.starts_with("mu-"), "{name}");
        assert!(close(p.schedule.at(0.0).0, ws), "{name} starts at 2.1");
        // The literature variant runs 0.9 → 0.4.
        let lit = preset(&format!("{name}-lit")).expect(name);
        assert!(close(lit.schedule.at(0.0).0, 0.9) && close(lit.schedule.at(1.0).0, 0.4));
        assert_eq!(lit.schedule.coefficients, p.schedule.coefficients);
    }
    assert!(preset("mupso").expect("mupso").mutation.is_some());
    assert!(preset("spso").expect("spso").mutation.is_none());
    assert!(preset("PSO11").is_ok(), "names are case-insensitive");
    let custom = preset_with_range("pso1", 1.0, 0.5).expect("pso1");
    assert!(close(custom.schedule.at(0.5).0, 0.75));
}

#[test]
fn every_listed_name_resolves_and_unknown_lists_them() {
    let names = preset_names();
    assert!(names.len() >= 20);
    for n in &names {
        preset(n).unwrap_or_else(|e| panic!("{n}: {e}"));
    }
    for bad in ["pso14", "pso0", "spso-lit", "pso1-lit-lit", ""] {
        let err = preset(bad).expect_err(bad).to_string();
        assert!(err.contains("pso13") && err.contains("mu-mldiw"), "{err}");
    }
    assert!(preset_with_range("spso", 0.9, 0.4).is_err());
}

#[test]
fn schedules_round_trip_through_serde() {
    for n in preset_names() {
        let p = preset(&n).expect("listed");
        let toml = toml::to_string(&p).expect("serialise");
        let back: swarmik::pso::Preset = toml::from_str(&toml).expect("deserialise");
        assert_eq!(back, p, "{n}: {toml}");
    }
    let s: Schedule = toml::from_str(
        "[inertia]\nlaw = \"eq15\"\nw_start = 2.1\nw_end = 0.6\n\
         [coefficients]\nlaw = \"eqs16_17\"\nc1 = 2.24\nc2_start = 1.8\nc2_end = 3.9\n",
    )
    .expect("defaults for n_w and m");
    assert_eq!(s, preset("pso11").expect("pso11").schedule);
    let bad: Result<Schedule, _> = toml::from_str(
        "[inertia]\nlaw = \"constant\"\nw = 1.0\nextra = 2\n\
         [coefficients]\nlaw = \"constant\"\nc1 = 1.0\nc2 = 1.0\n",
    );
    assert!(bad.is_err(), "unknown fields are rejected");
}
