#include "connections.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "mograph/error.hpp"
#include "request_frame.hpp"

namespace mograph::server {

static double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr size_t kMaxHead = 64u << 10;  // request line + headers; more gets 431

struct ConnectionLoop::Conn {
    int fd = -1;
    std::string peer_ip, local_ip;
    int peer_port = 0, local_port = 0;
    std::string buf;             // received and not yet consumed by a request
    RequestFrame frame;          // of the request at the front of buf, once its head is complete
    double waiting_since = 0;    // when it began waiting for its next request
    double first_byte = -1;      // when that request's first byte arrived
    double head_done = -1;       // when its head was complete
    int served = 0;              // requests answered on this connection
    bool keep = false;           // set by the pool: back to waiting (else closed)
};

// The bytes of one connection as httplib reads them: first what the loop collected, then the
// socket, each read or write bounded by the I/O timeout and the request's deadline.
class ConnStream : public httplib::Stream {
public:
    // limit: bytes of the request when it has no body (httplib would read a body-less POST to
    // the end of the connection); 0 = no limit.
    ConnStream(ConnectionLoop::Conn& c, double deadline, double io, size_t limit)
        : c_(c), deadline_(deadline), io_(io), limit_(limit) {}
    size_t consumed() const { return consumed_; }

    bool is_readable() const override { return off_ < c_.buf.size() || wait(POLLIN); }
    bool is_writable() const override { return wait(POLLOUT); }
    ssize_t read(char* ptr, size_t size) override {
        if (limit_) {
            if (consumed_ >= limit_) return 0;
            size = std::min(size, limit_ - consumed_);
        }
        if (off_ >= c_.buf.size()) {
            c_.buf.clear();
            off_ = 0;
            ssize_t n = fill();
            if (n <= 0) return n;
        }
        size_t k = std::min(size, c_.buf.size() - off_);
        std::memcpy(ptr, c_.buf.data() + off_, k);
        off_ += k;
        consumed_ += k;
        return ssize_t(k);
    }
    ssize_t write(const char* ptr, size_t size) override {
        size_t done = 0;
        while (done < size) {
            ssize_t k = ::send(c_.fd, ptr + done, size - done, MSG_NOSIGNAL);
            if (k > 0) {
                done += size_t(k);
            } else if (k < 0 && errno == EINTR) {
                continue;
            } else if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
                if (!wait(POLLOUT)) return -1;
            } else {
                return -1;
            }
        }
        return ssize_t(size);
    }
    void get_remote_ip_and_port(std::string& ip, int& port) const override { ip = c_.peer_ip, port = c_.peer_port; }
    void get_local_ip_and_port(std::string& ip, int& port) const override { ip = c_.local_ip, port = c_.local_port; }
    socket_t socket() const override { return c_.fd; }
    // What is left in the buffer after this request (the start of a pipelined next one).
    void drop_consumed() { c_.buf.erase(0, off_), off_ = 0; }

private:
    bool wait(short events) const {
        double left = std::min(io_, deadline_ - now_s());
        if (left <= 0) return false;
        pollfd p{c_.fd, events, 0};
        int r;
        do r = ::poll(&p, 1, int(left * 1000) + 1);
        while (r < 0 && errno == EINTR);
        return r > 0 && !(p.revents & (POLLERR | POLLNVAL));
    }
    ssize_t fill() {
        char tmp[16384];
        for (;;) {
            ssize_t n = ::recv(c_.fd, tmp, sizeof tmp, 0);
            if (n > 0) {
                c_.buf.append(tmp, size_t(n));
                return n;
            }
            if (n == 0) return 0;
            if (errno == EINTR) continue;
            if ((errno == EAGAIN || errno == EWOULDBLOCK) && wait(POLLIN)) continue;
            return -1;
        }
    }

    ConnectionLoop::Conn& c_;
    size_t off_ = 0, consumed_ = 0;
    double deadline_, io_;
    size_t limit_;
};

// A reply the loop writes itself (the connection is closed after it): JSON like every error.
static std::string raw_reply(int status, const char* reason, const std::string& message) {
    std::string body = "{\"error\":\"" + message + "\"}";
    return "HTTP/1.1 " + std::to_string(status) + " " + reason +
           "\r\nContent-Type: application/json; charset=utf-8\r\nContent-Length: " + std::to_string(body.size()) +
           "\r\nConnection: close\r\n\r\n" + body;
}

ConnectionLoop::ConnectionLoop(RequestServer& srv, ConnectionOptions options) : srv_(srv), opt_(options) {
    opt_.threads = std::max(1, opt_.threads);
    opt_.max_connections = std::max(opt_.threads, opt_.max_connections);
}

ConnectionLoop::~ConnectionLoop() {
    stop();
    for (auto& t : pool_)
        if (t.joinable()) t.join();
    for (auto& c : conns_)
        if (c) ::close(c->fd);
    if (listen_fd_ >= 0) ::close(listen_fd_);
    if (epoll_fd_ >= 0) ::close(epoll_fd_);
    if (wake_fd_ >= 0) ::close(wake_fd_);
}

static std::string address_text(const sockaddr_storage& a, int& port) {
    char text[INET6_ADDRSTRLEN] = "";
    if (a.ss_family == AF_INET) {
        auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
        ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof text);
        port = ntohs(v4->sin_port);
    } else if (a.ss_family == AF_INET6) {
        auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
        ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof text);
        port = ntohs(v6->sin6_port);
    }
    return text;
}

int ConnectionLoop::bind(const std::string& host, int port) {
    const std::string where = host + ":" + std::to_string(port);
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* found = nullptr;
    if (int e = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found); e != 0)
        throw InputError("cannot listen on " + where + ": " + ::gai_strerror(e));
    std::string why = "no address";
    for (addrinfo* ai = found; ai && listen_fd_ < 0; ai = ai->ai_next) {
        int fd = ::socket(ai->ai_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        if (fd < 0) continue;
        int yes = 1;
        ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);  // restart over TIME_WAIT
        // httplib listens with a backlog of 5, which drops handshakes in a burst; 1024 here.
        if (::bind(fd, ai->ai_addr, ai->ai_addrlen) == 0 && ::listen(fd, 1024) == 0) {
            listen_fd_ = fd;
        } else {
            why = std::strerror(errno);
            ::close(fd);
        }
    }
    ::freeaddrinfo(found);
    if (listen_fd_ < 0) throw InputError("cannot listen on " + where + ": " + why);
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    int bound = 0;
    address_text(a, bound);

    epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
    wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (epoll_fd_ < 0 || wake_fd_ < 0) throw InputError(std::string("cannot create the connection loop: ") + std::strerror(errno));
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = listen_fd_;
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev);
    ev.data.fd = wake_fd_;
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev);
    return bound;
}

void ConnectionLoop::stop() {
    stopping_ = true;
    if (wake_fd_ >= 0) {
        uint64_t one = 1;
        [[maybe_unused]] auto n = ::write(wake_fd_, &one, sizeof one);
    }
    cv_.notify_all();
}

ConnectionStats ConnectionLoop::stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stats_;
}

void ConnectionLoop::run() {
    if (listen_fd_ < 0) throw InputError("the connection loop is not bound");
    for (int i = 0; i < opt_.threads; ++i) pool_.emplace_back([this] { worker(); });
    epoll_event events[256];
    while (!stopping_) {
        int n = ::epoll_wait(epoll_fd_, events, 256, 250);
        for (int i = 0; i < n && !stopping_; ++i) {
            int fd = events[i].data.fd;
            if (fd == listen_fd_) {
                accept_all();
            } else if (fd == wake_fd_) {
                uint64_t v;
                [[maybe_unused]] auto r = ::read(wake_fd_, &v, sizeof v);
                take_returned();
            } else if (fd < int(conns_.size()) && conns_[fd]) {
                on_readable(*conns_[fd]);
            }
        }
        double now = now_s();
        if (now - last_expire_ >= 0.25) expire(now);
    }
    // Stop: the pool finishes the requests it holds; every connection is then closed.
    cv_.notify_all();
    for (auto& t : pool_) t.join();
    pool_.clear();
    take_returned();
    for (size_t fd = 0; fd < conns_.size(); ++fd)
        if (conns_[fd]) close_conn(int(fd));
    ::close(listen_fd_);
    listen_fd_ = -1;
}

void ConnectionLoop::accept_all() {
    while (open_ < opt_.max_connections) {
        sockaddr_storage a{};
        socklen_t len = sizeof a;
        int fd = ::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) {
            if (errno == EINTR || errno == ECONNABORTED) continue;
            if (errno == EMFILE || errno == ENFILE) break;  // retried on the next wake
            return;                                         // EAGAIN: nothing more waiting
        }
        if (fd >= FD_SETSIZE) {  // httplib's request code answers 500 to such descriptors
            ::close(fd);
            continue;
        }
        int yes = 1;  // replies are written as head and body: without NODELAY, Nagle holds the body
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
        auto c = std::make_unique<Conn>();
        c->fd = fd;
        c->peer_ip = address_text(a, c->peer_port);
        sockaddr_storage l{};
        len = sizeof l;
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&l), &len);
        c->local_ip = address_text(l, c->local_port);
        c->waiting_since = now_s();
        if (fd >= int(conns_.size())) conns_.resize(size_t(fd) + 1);
        epoll_event ev{};
        ev.events = EPOLLIN | EPOLLRDHUP | EPOLLET;
        ev.data.fd = fd;
        ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev);
        conns_[fd] = std::move(c);
        ++open_;
        std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.accepted;
        stats_.open = open_;
    }
    if (open_ >= opt_.max_connections && !listening_paused_) {  // the kernel queues the rest
        ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd_, nullptr);
        listening_paused_ = true;
    }
}

// Reads what arrived (edge-triggered: until EAGAIN), then dispatches a complete request.
void ConnectionLoop::on_readable(Conn& c) {
    const int fd = c.fd;
    bool eof = false;
    const size_t hold = kMaxHead + opt_.buffered_body;
    while (c.buf.size() < hold) {
        char tmp[16384];
        ssize_t n = ::recv(fd, tmp, sizeof tmp, 0);
        if (n > 0) {
            if (c.first_byte < 0) c.first_byte = now_s();
            c.buf.append(tmp, size_t(n));
        } else if (n == 0) {
            eof = true;
            break;
        } else if (errno == EINTR) {
            continue;
        } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
            break;
        } else {
            return close_conn(fd);
        }
    }
    try_dispatch(fd);
    if (eof && fd < int(conns_.size()) && conns_[fd]) close_conn(fd);  // not dispatched: incomplete
}

void ConnectionLoop::try_dispatch(int fd) {
    Conn& c = *conns_[fd];
    if (c.buf.empty()) return;
    c.frame = frame_request(c.buf, kMaxHead, opt_.buffered_body);
    if (c.frame.state == RequestFrame::TooLarge) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            ++stats_.heads_too_large;
        }
        return close_conn(fd, Refusal::HeadTooLarge);
    }
    if (c.frame.state == RequestFrame::Incomplete) return;
    if (c.head_done < 0) c.head_done = now_s();
    if (c.buf.size() < c.frame.dispatch_bytes) return;  // wait for the (small) body
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
    std::lock_guard<std::mutex> lock(mutex_);
    ready_.push_back(std::move(conns_[fd]));
    cv_.notify_one();
}

void ConnectionLoop::count(uint64_t ConnectionStats::*field) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++(stats_.*field);
}

// Deadlines of the connections waiting in the loop: a silent one is closed, one whose head or
// small body does not arrive in time gets 408.
void ConnectionLoop::expire(double now) {
    last_expire_ = now;
    for (size_t fd = 0; fd < conns_.size(); ++fd) {
        Conn* c = conns_[fd].get();
        if (!c) continue;
        if (c->buf.empty()) {  // between requests: a new connection may wait longer than a kept one
            if (now - c->waiting_since > (c->served ? opt_.idle_timeout : opt_.header_timeout)) close_conn(int(fd));
        } else if (c->head_done < 0) {
            if (now - c->first_byte > opt_.header_timeout) {
                count(&ConnectionStats::header_timeouts);
                close_conn(int(fd), Refusal::HeadTimeout);
            }
        } else if (now - c->head_done > opt_.body_timeout) {
            count(&ConnectionStats::body_timeouts);
            close_conn(int(fd), Refusal::BodyTimeout);
        }
    }
}

void ConnectionLoop::close_conn(int fd, Refusal why) {
    std::unique_ptr<Conn> c = std::move(conns_[fd]);
    if (!c) return;
    if (why != Refusal::None) {  // best effort: the socket is non-blocking and about to close
        auto secs = [](double s) { char t[32]; std::snprintf(t, sizeof t, "%g", s); return std::string(t); };
        std::string r =
            why == Refusal::HeadTooLarge ? raw_reply(431, "Request Header Fields Too Large", "the request head is over " + std::to_string(kMaxHead) + " bytes")
            : why == Refusal::HeadTimeout ? raw_reply(408, "Request Timeout", "request timeout: the request head did not arrive within " + secs(opt_.header_timeout) + " s")
                                          : raw_reply(408, "Request Timeout", "request timeout: the request body did not arrive within " + secs(opt_.body_timeout) + " s");
        [[maybe_unused]] auto n = ::send(fd, r.data(), r.size(), MSG_NOSIGNAL);
    }
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
    ::close(fd);
    --open_;
    if (listening_paused_ && open_ < opt_.max_connections && listen_fd_ >= 0) {
        epoll_event ev{};
        ev.events = EPOLLIN;
        ev.data.fd = listen_fd_;
        ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev);
        listening_paused_ = false;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.open = open_;
}

// Connections the pool is done with: kept ones wait for their next request (which may already
// be in their buffer, pipelined), the others are closed.
void ConnectionLoop::take_returned() {
    std::deque<std::unique_ptr<Conn>> back;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        back.swap(returned_);
    }
    const double now = now_s();
    for (auto& c : back) {
        const int fd = c->fd;
        conns_[fd] = std::move(c);
        Conn& k = *conns_[fd];
        if (!k.keep || stopping_) {
            close_conn(fd);
            continue;
        }
        k.waiting_since = now;
        k.first_byte = k.buf.empty() ? -1 : now;
        k.head_done = -1;
        epoll_event ev{};
        ev.events = EPOLLIN | EPOLLRDHUP | EPOLLET;  // reports bytes that are already there, too
        ev.data.fd = fd;
        ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev);
        try_dispatch(fd);
    }
}

void ConnectionLoop::worker() {
    for (;;) {
        std::unique_ptr<Conn> c;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            cv_.wait(lock, [&] { return stopping_ || !ready_.empty(); });
            if (ready_.empty()) return;  // stopping, nothing left to answer
            c = std::move(ready_.front());
            ready_.pop_front();
        }
        serve(*c);
        {
            std::lock_guard<std::mutex> lock(mutex_);
            returned_.push_back(std::move(c));
        }
        uint64_t one = 1;
        [[maybe_unused]] auto n = ::write(wake_fd_, &one, sizeof one);
    }
}

// One request through httplib. Its body may not have been read (a refusal answered before the
// body, e.g. 401 or 415): a body the loop already holds is skipped, a longer one closes the
// connection, so its bytes are never taken for the next request.
void ConnectionLoop::serve(Conn& c) {
    const RequestFrame f = c.frame;
    double deadline = now_s() + opt_.body_timeout + double(f.content_length) / 65536.0;
    ConnStream s(c, deadline, opt_.io_timeout, f.bodyless ? f.head_bytes : 0);
    const bool last = c.served + 1 >= opt_.keep_alive_max || stopping_;
    bool closed = false;
    bool ok = srv_.process(s, last, closed);
    ++c.served;
    s.drop_consumed();
    bool whole = true;
    if (f.length_known && s.consumed() < f.head_bytes + f.content_length) {
        size_t missing = f.head_bytes + f.content_length - s.consumed();
        if (missing <= c.buf.size()) c.buf.erase(0, missing);
        else whole = false;
    }
    c.keep = ok && !closed && !last && whole && !stopping_;
    if (!c.keep) ::shutdown(c.fd, SHUT_WR);
}

}  // namespace mograph::server
