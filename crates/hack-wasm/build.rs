// Cargo takes a package's build-dependencies into the build only when it has a build script.
fn main() {}
