//! In-process timings of the front end (parse → check → elaborate) and of the conic
//! compile, on the benchmark specs: median and spread over repeated runs, so that a
//! change to the elaborator can be judged without process start-up and solver noise.
//! `cargo bench --bench front_end [-- FAMILY_NNN …]` (default: every bench instance).
//! The end-to-end comparison against the peers is `bench/run.sh`; this is its
//! microscope for the "compile" column.

use std::time::Instant;

use lmi_dsl::ParamSource;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let wanted: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let names = [
        "lyap_n005",
        "lyap_n010",
        "lyap_n020",
        "lyap_n050",
        "lyap_n100",
        "lyap_n150",
        "hinf_n005",
        "hinf_n020",
        "hinf_n040",
        "hinf_n080",
        "disk_hinf_n020",
        "disk_hinf_n040",
    ];
    println!(
        "{:16} {:>7} {:>12} {:>12} {:>12} {:>6}",
        "instance", "nnz(k)", "front ms", "compile ms", "sum ms", "reps"
    );
    for name in names {
        if !wanted.is_empty() && !wanted.iter().any(|w| name.contains(w.as_str())) {
            continue;
        }
        let family = name.rsplit_once("_n").map(|(f, _)| f).unwrap_or(name);
        let spec_path = format!("{root}/bench/specs/{family}.lmi");
        let data_path = format!("{root}/bench/instances/{name}.json");
        let (Ok(spec), Ok(data)) = (
            std::fs::read_to_string(&spec_path),
            std::fs::read_to_string(&data_path),
        ) else {
            println!("{name:16} (missing {spec_path} or {data_path})");
            continue;
        };
        let params = [ParamSource::Data {
            file: data_path.clone(),
            text: data,
            pointer: Some("/data".into()),
        }];
        let settings = lmi_solver::SolverSettings::default();
        let (mut front, mut comp, mut sum) = (Vec::new(), Vec::new(), Vec::new());
        let mut nnz = 0;
        let t_all = Instant::now();
        let mut reps = 0;
        while reps < 5 || (t_all.elapsed().as_secs_f64() < 3.0 && reps < 200) {
            let t0 = Instant::now();
            let c = lmi_dsl::compile(&spec_path, &spec, &params);
            let t1 = Instant::now();
            let Some(problem) = c.problem.as_ref() else {
                println!("{name:16} does not compile");
                break;
            };
            let Ok(compiled) = lmi_solver::compile(problem, &settings) else {
                println!("{name:16} conic compile failed");
                break;
            };
            let t2 = Instant::now();
            nnz = compiled.conic.a_val.len();
            front.push((t1 - t0).as_secs_f64() * 1e3);
            comp.push((t2 - t1).as_secs_f64() * 1e3);
            sum.push((t2 - t0).as_secs_f64() * 1e3);
            reps += 1;
            drop(compiled);
            drop(c);
        }
        if reps == 0 {
            continue;
        }
        println!(
            "{name:16} {:>7} {:>12.3} {:>12.3} {:>12.3} {:>6}",
            nnz / 1000,
            median(&mut front),
            median(&mut comp),
            median(&mut sum),
            reps
        );
    }
}
