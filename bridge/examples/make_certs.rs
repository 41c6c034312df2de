//! `cargo run -p fdi-bridge --example make_certs -- DIR [NAME]...`: a test CA and
//! certificates for the example deployment (`bridge/deploy/`): `DIR/ca.pem`, and for the
//! router and each NAME (default: fdi-bridge, robot-1 … robot-4) `DIR/NAME.pem` and
//! `DIR/NAME-key.pem`. Every certificate names localhost and 127.0.0.1 and may serve as a
//! client and as a server. For trials on one machine: a deployment's CA belongs to whoever
//! runs it, and its keys are never committed.

use std::path::Path;

use rcgen::{
    BasicConstraints, CertificateParams, CertifiedIssuer, DnType, ExtendedKeyUsagePurpose, IsCa, KeyPair,
    KeyUsagePurpose,
};

/// A CA (self-signed) whose certificate is written to `dir/ca.pem`.
pub fn make_ca(dir: &Path, file: &str, common_name: &str) -> Result<CertifiedIssuer<'static, KeyPair>, String> {
    let mut params = CertificateParams::new(Vec::<String>::new()).map_err(|e| e.to_string())?;
    params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    params.distinguished_name.push(DnType::CommonName, common_name);
    params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    let key = KeyPair::generate().map_err(|e| e.to_string())?;
    let ca = CertifiedIssuer::self_signed(params, key).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    std::fs::write(dir.join(file), ca.pem()).map_err(|e| e.to_string())?;
    Ok(ca)
}

/// A certificate with common name `name`, signed by `ca`: `dir/NAME.pem`, `dir/NAME-key.pem`.
pub fn make_cert(dir: &Path, name: &str, ca: &CertifiedIssuer<'static, KeyPair>) -> Result<(), String> {
    let mut params =
        CertificateParams::new(vec!["localhost".to_string(), "127.0.0.1".to_string()]).map_err(|e| e.to_string())?;
    params.distinguished_name.push(DnType::CommonName, name);
    params.extended_key_usages = vec![ExtendedKeyUsagePurpose::ServerAuth, ExtendedKeyUsagePurpose::ClientAuth];
    params.key_usages = vec![KeyUsagePurpose::DigitalSignature, KeyUsagePurpose::KeyEncipherment];
    let key = KeyPair::generate().map_err(|e| e.to_string())?;
    let cert = params.signed_by(&key, ca).map_err(|e| e.to_string())?;
    std::fs::write(dir.join(format!("{name}.pem")), cert.pem()).map_err(|e| e.to_string())?;
    std::fs::write(dir.join(format!("{name}-key.pem")), key.serialize_pem()).map_err(|e| e.to_string())?;
    Ok(())
}

#[allow(dead_code)]
fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let dir = args.next().ok_or("usage: make_certs DIR [NAME]...")?;
    let dir = Path::new(&dir);
    let mut names: Vec<String> = args.collect();
    if names.is_empty() {
        names = ["fdi-bridge", "robot-1", "robot-2", "robot-3", "robot-4"]
            .map(String::from)
            .to_vec();
    }
    let ca = make_ca(dir, "ca.pem", "fdi example CA")?;
    for name in std::iter::once("router".to_string()).chain(names) {
        make_cert(dir, &name, &ca)?;
    }
    println!("wrote {}", dir.display());
    Ok(())
}
