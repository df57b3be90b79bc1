fn show(v: &clip_imaging::io::MatValue, name: &str, depth: usize) {
    use clip_imaging::io::MatValue;
    let pad = "  ".repeat(depth);
    match v {
        MatValue::Array(a) => println!(
            "{pad}{name}: {:?} {:?} first {:?}",
            a.class(),
            a.dims(),
            &a.column_major()[..a.len().min(4)]
        ),
        MatValue::Struct(f) => {
            println!("{pad}{name}: struct");
            for (n, x) in f {
                show(x, n, depth + 1)
            }
        }
        other => println!("{pad}{name}: {}", other.kind()),
    }
}
fn main() {
    for p in std::env::args().skip(1) {
        let t = std::time::Instant::now();
        let f = clip_imaging::io::MatFile::read(std::path::Path::new(&p)).unwrap();
        println!("{p} read in {:?}", t.elapsed());
        for n in f.names() {
            show(f.get(n).unwrap(), n, 1);
        }
    }
}
