// The server's connection loop in front of httplib. httplib 0.11 gives every connection a
// thread from accept to close, so 32 clients sending a byte per second stop the server. Here one
// epoll thread accepts, waits for each request's head (and a body up to a small size) without
// holding a thread, and cuts off heads that take longer than a deadline (408). Only complete
// requests go to a fixed pool of threads, which run httplib's own request processing (routing,
// handlers, replies: RequestServer::process). Idle keep-alive connections wait in epoll too.
// Threads are therefore fixed (the pool), and a slow client costs one descriptor and its bytes.
#pragma once
#include <httplib.h>
#undef _res  // httplib.h pulls in <resolv.h>, whose _res macro breaks Eigen's headers

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace mograph::server {

// httplib's Server with its request processing (protected there) callable from our loop.
class RequestServer : public httplib::Server {
public:
    bool process(httplib::Stream& stream, bool close_connection, bool& connection_closed) {
        return process_request(stream, close_connection, connection_closed, nullptr);
    }
};

struct ConnectionOptions {
    int threads = 32;                 // requests processed at once
    int max_connections = 768;        // open at once; more wait in the kernel's listen queue
    double header_timeout = 60;       // s from a request's first byte to its complete head (408)
    double idle_timeout = 5;          // s a keep-alive connection may wait for its next request
    double body_timeout = 60;         // s for a body, plus 1 s per 64 KiB of Content-Length (408)
    double io_timeout = 5;            // s for one read or write to make progress
    size_t buffered_body = 1u << 20;  // body bytes collected before a thread takes the request
    int keep_alive_max = 1000;        // requests on one connection
};

struct ConnectionStats {
    uint64_t accepted = 0, header_timeouts = 0, body_timeouts = 0, heads_too_large = 0;
    int open = 0;
};

class ConnectionLoop {
public:
    ConnectionLoop(RequestServer& srv, ConnectionOptions options);
    ~ConnectionLoop();
    ConnectionLoop(const ConnectionLoop&) = delete;
    ConnectionLoop& operator=(const ConnectionLoop&) = delete;

    // Binds and listens (port 0 = any free one); returns the port. Throws InputError.
    int bind(const std::string& host, int port);
    void run();   // serves on this thread until stop()
    void stop();  // any thread; run() returns once the requests in progress are answered
    ConnectionStats stats() const;

    struct Conn;  // one client connection (connections.cpp)

private:
    void accept_all();
    void on_readable(Conn& c);
    void try_dispatch(int fd);
    void expire(double now);
    enum class Refusal { None, HeadTooLarge, HeadTimeout, BodyTimeout };  // what close_conn answers first
    void close_conn(int fd, Refusal why = Refusal::None);
    void count(uint64_t ConnectionStats::*field);
    void take_returned();
    void worker();
    void serve(Conn& c);  // on a pool thread: one request, then back to the loop or closed

    RequestServer& srv_;
    ConnectionOptions opt_;
    int listen_fd_ = -1, epoll_fd_ = -1, wake_fd_ = -1;
    bool listening_paused_ = false;
    std::atomic<bool> stopping_{false};
    std::vector<std::unique_ptr<Conn>> conns_;  // by descriptor; owned by the loop while waiting
    int open_ = 0;
    double last_expire_ = 0;

    mutable std::mutex mutex_;  // guards the two queues and stats_
    std::condition_variable cv_;
    std::deque<std::unique_ptr<Conn>> ready_;     // loop -> pool
    std::deque<std::unique_ptr<Conn>> returned_;  // pool -> loop (kept alive) or to close
    std::vector<std::thread> pool_;
    ConnectionStats stats_;
};

}  // namespace mograph::server
