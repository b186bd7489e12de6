// mograph-server: the REST API and the web app over HTTP (the README section "mograph-server" documents it).
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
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
    cli.add_option("--max-upload", o.max_upload, "largest upload in bytes (larger: 413)")->capture_default_str();
    cli.add_option("--debug-build-delay-ms", o.debug_build_delay_ms,
                   "test hook: each build waits this long before its last file is stored")->group("");
    CLI11_PARSE(cli, argc, argv);
    std::signal(SIGPIPE, SIG_IGN);  // a client hanging up must not kill the server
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
