//! `rotometer token create`: make an API token directly in the database (the first admin
//! token of a fresh install). The secret is printed as the last line of output, once.

use rotometer_server::auth::{self, Role};
use rotometer_server::config::StoreArgs;
use rotometer_server::db;

/// Arguments of `rotometer token`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub command: TokenCommand,
}

#[derive(Debug, clap::Subcommand)]
pub enum TokenCommand {
    /// Create a token and print its secret (last line of output).
    Create(CreateArgs),
}

#[derive(Debug, clap::Args)]
pub struct CreateArgs {
    #[command(flatten)]
    pub store: StoreArgs,
    /// A server-admin token (may create studies and do everything).
    #[arg(long)]
    pub admin: bool,
    /// Grant a role in a study: `STUDY_ID:admin|uploader|viewer` (repeatable).
    #[arg(long = "role", value_name = "STUDY:ROLE")]
    pub roles: Vec<String>,
    /// A label to recognise the token by.
    #[arg(long)]
    pub label: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        TokenCommand::Create(a) => create(a),
    }
}

fn create(a: CreateArgs) -> anyhow::Result<()> {
    let mut grants = Vec::new();
    for r in &a.roles {
        let (study, role) = r
            .rsplit_once(':')
            .ok_or_else(|| anyhow::anyhow!("--role '{r}': expected STUDY_ID:ROLE"))?;
        let role =
            Role::parse(role).ok_or_else(|| anyhow::anyhow!("--role '{r}': role must be admin, uploader or viewer"))?;
        grants.push((study.to_string(), role));
    }
    if !a.admin && grants.is_empty() {
        anyhow::bail!("say what the token may do: --admin (server admin) and/or --role STUDY:ROLE");
    }
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build()?;
    let secret = rt.block_on(async {
        std::fs::create_dir_all(&a.store.data_dir)?;
        let pool = db::connect(&a.store.database_url()).await?;
        for (study, _) in &grants {
            if db::studies::get(&pool, study).await?.is_none() {
                anyhow::bail!("study '{study}' does not exist");
            }
        }
        let mut tx = db::begin_write(&pool).await?;
        let (row, secret) = auth::create_token(&mut tx, a.label.as_deref(), a.admin, &grants, None).await?;
        db::audit::append(
            &mut *tx,
            &db::audit::Actor::default(),
            "token.create",
            None,
            Some(&row.id),
            Some(&serde_json::json!({"server_admin": a.admin, "via": "cli"})),
        )
        .await?;
        tx.commit().await?;
        pool.close().await;
        eprintln!(
            "created token {} (server admin: {}); the secret below is shown only once",
            row.id, a.admin
        );
        Ok::<_, anyhow::Error>(secret)
    })?;
    println!("{secret}");
    Ok(())
}
