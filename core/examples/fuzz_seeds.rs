//! Writes the fuzz targets' seed corpus: `cargo run -p rotometer-core --example fuzz_seeds`
//! (creates `fuzz/corpus/cwa/` and `fuzz/corpus/csv/`).

#[path = "../tests/fuzz_seeds/mod.rs"]
mod fuzz_seeds;

fn main() -> std::io::Result<()> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus");
    for (dir, seeds) in [("cwa", fuzz_seeds::cwa_seeds()), ("csv", fuzz_seeds::csv_seeds())] {
        let d = root.join(dir);
        std::fs::create_dir_all(&d)?;
        for (name, bytes) in seeds {
            std::fs::write(d.join(name), bytes)?;
        }
        println!("wrote {}", d.display());
    }
    Ok(())
}
