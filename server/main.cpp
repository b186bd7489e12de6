// mograph-server: the REST API and the web app over HTTP (the README section "mograph-server" documents it).
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "app.hpp"
#include "mograph/error.hpp"

int main(int argc, char** argv) {
    mograph::server::ServerOptions o;
    CLI::App cli{"mograph-server: motion graphs and policies over HTTP, and the web app"};
    cli.add_option("--port", o.port, "TCP port (0 = any free one)")->capture_default_str();
    cli.add_option("--host", o.host, "address to listen on")->capture_default_str();
    cli.add_option("--web", o.web_dir, "folder of the web app (static files)");
    cli.add_option("--data", o.data_dir, "folder of motion files listed by /api/datasets");
    cli.add_option("--store", o.store_dir, "folder for uploads, graphs and policies")->capture_default_str();
    cli.add_option("--workers", o.workers, "build / training threads")->check(CLI::Range(1, 64))->capture_default_str();
    cli.add_option("--http-threads", o.http_threads, "connections served at once")->check(CLI::Range(2, 1024))->capture_default_str();
    cli.add_option("--max-upload", o.max_upload, "largest upload in bytes (larger: 413; 4MiB-style sizes too)")
        ->transform(CLI::AsSizeValue(false))->capture_default_str();
    // Who may write (README: "Sharing one server").
    std::string token_file;
    cli.add_option("--write-token", token_file,
                   "file holding the write token: POSTs then need 'Authorization: Bearer <token>' (else 401/403); "
                   "also $MOGRAPH_WRITE_TOKEN_FILE, or the token itself in $MOGRAPH_WRITE_TOKEN");
    cli.add_flag("--read-only", o.read_only, "serve what the store holds; every POST gets 403");
    cli.add_option("--allow-origin", o.allow_origins,
                   "a page origin besides the server's own that may write, e.g. http://lab-pc:9000 (repeatable)");
    // How much: the store, and each client (by remote address). 0 = no limit.
    cli.add_option("--store-max-bytes", o.store_max_bytes, "store size limit: the least recently used artifacts go first (else 507)")
        ->transform(CLI::AsSizeValue(false))->capture_default_str();
    cli.add_option("--uploads-max", o.uploads_max, "number of uploads kept: the least recently used go first (else 507)")
        ->capture_default_str();
    cli.add_option("--client-rps", o.client_rps, "requests per second per client (over: 429 + Retry-After)")
        ->check(CLI::NonNegativeNumber)->capture_default_str();
    cli.add_option("--client-burst", o.client_burst, "requests a client may save up (0 = twice --client-rps)")
        ->check(CLI::NonNegativeNumber)->capture_default_str();
    cli.add_option("--client-jobs", o.client_jobs, "builds or training runs in flight per client (over: 429)")
        ->check(CLI::Range(0, 1 << 20))->capture_default_str();
    cli.add_option("--max-connections", o.max_connections, "connections open at once (more wait in the listen queue)")
        ->check(CLI::Range(4, 1000))->capture_default_str();
    cli.add_option("--header-timeout", o.header_timeout, "seconds for a request head to arrive (slower: 408)")
        ->check(CLI::Range(1.0, 3600.0))->capture_default_str();
    // Graph builds as MPI jobs (README: "Database scale").
    auto* mpi = cli.add_option("--mpi", o.mpi,
                               "build graphs as MPI jobs: this launcher command runs 'mograph graph build-job DIR', "
                               "e.g. --mpi \"mpirun -np 8\" (split into words, no shell; default: build in process)");
    cli.add_option("--mograph", o.mograph, "the mograph program the MPI ranks run (default: the one beside mograph-server)")
        ->needs(mpi);
    cli.add_option("--debug-build-delay-ms", o.debug_build_delay_ms,
                   "test hook: each build waits this long before its last file is stored")->group("");
    CLI11_PARSE(cli, argc, argv);
    std::signal(SIGPIPE, SIG_IGN);  // a client hanging up must not kill the server
    try {  // the token: from the flag's file, else the environment; never printed
        const char* env_file = std::getenv("MOGRAPH_WRITE_TOKEN_FILE");
        const char* env_token = std::getenv("MOGRAPH_WRITE_TOKEN");
        if (!token_file.empty())
            o.write_token = mograph::server::read_write_token(token_file, "--write-token");
        else if (env_file && *env_file)
            o.write_token = mograph::server::read_write_token(env_file, "MOGRAPH_WRITE_TOKEN_FILE");
        else if (env_token && *env_token)
            o.write_token = mograph::server::checked_write_token(env_token, "MOGRAPH_WRITE_TOKEN");
    } catch (const mograph::InputError& e) {
        std::fprintf(stderr, "mograph-server: %s\n", e.what());
        return 2;
    }
    for (const std::string* dir : {&o.web_dir, &o.data_dir})
        if (!dir->empty() && !std::filesystem::is_directory(*dir)) {
            std::fprintf(stderr, "mograph-server: %s is not a folder\n", dir->c_str());
            return 2;
        }
    try {
        mograph::server::HttpServer server(o);
        server.run();
    } catch (const mograph::InputError& e) {
        std::fprintf(stderr, "mograph-server: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mograph-server: %s\n", e.what());
        return 1;
    }
    return 0;
}
