//! `wrt_keystore_documents`: the XML documents of the node set's SROS2 keystore, made from the
//! endpoint tables ([`wrt_nodes::keystore`]), on stdout; `launch-scripts/keystore` signs them.
//!
//! ```text
//! wrt_keystore_documents enclaves
//! wrt_keystore_documents governance --domain 0
//! wrt_keystore_documents permissions --enclave /wrt/sim_arm --domain 0 \
//!     --not-before 2026-01-01T00:00:00 --not-after 2036-01-01T00:00:00
//! ```

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use wrt_nodes::keystore;
use wrt_nodes::ros::participant::domain_id;

/// Prints the enclaves, the governance document or an enclave's permissions document.
#[derive(Parser)]
#[command(name = "wrt_keystore_documents")]
struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(Subcommand)]
enum What {
    /// The enclaves of the node set, one a line.
    Enclaves,
    /// The governance document (governance.xml).
    Governance {
        /// The ROS domain id the document covers.
        #[arg(long)]
        domain: String,
    },
    /// The permissions document (permissions.xml) of one enclave.
    Permissions {
        /// The enclave, e.g. /wrt/sim_arm.
        #[arg(long)]
        enclave: String,
        /// The ROS domain id the grant covers.
        #[arg(long)]
        domain: String,
        /// Start of validity (the certificate's notBefore), YYYY-MM-DDTHH:MM:SS UTC.
        #[arg(long)]
        not_before: String,
        /// End of validity (the certificate's notAfter), YYYY-MM-DDTHH:MM:SS UTC.
        #[arg(long)]
        not_after: String,
    },
}

fn main() -> anyhow::Result<()> {
    match Args::parse().what {
        What::Enclaves => {
            for e in keystore::enclaves() {
                println!("{e}");
            }
        }
        What::Governance { domain } => {
            let domain = domain_id(Some(&domain)).context("--domain")?;
            print!("{}", keystore::governance_xml(domain));
        }
        What::Permissions {
            enclave,
            domain,
            not_before,
            not_after,
        } => {
            let domain = domain_id(Some(&domain)).context("--domain")?;
            let node = keystore::node_of_enclave(&enclave)?;
            let grant = keystore::grant(node)?;
            print!(
                "{}",
                keystore::permissions_xml(&enclave, &grant, domain, &not_before, &not_after)
            );
        }
    }
    Ok(())
}
