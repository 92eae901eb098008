use elastica_core::*;
#[test] fn d() {
  for a in [0.0,30.0,60.0,90.0] { let s=Scale::new(f64::to_radians(a),5.0,0.1,0.5,0.1).unwrap();
    println!("a={a} pmin={:?} pmax(S>=0.01)={:?} cross={:?}", range::p2_min(&s), range::p2_max_for_sensitivity(&s,0.01), range::steelyard_crossover(&s));
    for p in [5.2,6.0,10.0,100.0,1e6] { if let Ok(e)=equilibrium(&s,p) {
      let m2=invert::length(&s,e.a_eq_m).map(|x|(x.value/p-1.0, x.condition));
      let m1=invert::angles(5.0,e.psi0_rad,e.psie_rad).map(|x|(x.value/p-1.0, x.condition));
      let m3=invert::right_arm(&s,e.a_eq_m,e.psie_rad).map(|x|(x.value/p-1.0, x.condition));
      let m4=invert::stiffness(&s,e.a_eq_m,e.psi0_rad).map(|x|(x.value/0.1-1.0, x.condition));
      let o=|v:f64,sg:f64| Some(invert::Observation{value:v,sigma:sg});
      let f=invert::fused(&s,&invert::Readings{psi0_rad:o(e.psi0_rad,1e-3),psie_rad:o(e.psie_rad,1e-3),a_eq_m:o(e.a_eq_m,1e-4)}).map(|x|(x.p2_n/p-1.0,x.sigma_n,x.chi2,x.iterations));
      println!("  p={p} m1={m1:?} m2={m2:?} m3={m3:?} m4={m4:?} f={f:?}"); } }
  }
}
