// WebServer: the viewer's HTTP and WebSocket endpoint on civetweb (Debian's libcivetweb, which
// serves files and WebSockets from one C library). Serves the page's files from a folder and
// keeps the WebSocket clients of /ws.
//
// Threading: civetweb runs its own worker threads (accept, HTTP, WebSocket reads). Every send
// goes through this class from one thread (the viewer's step); the client list is guarded by a
// mutex that the close callback also takes, so a connection is never freed while a send is on
// it. A send blocks only the caller (the viewer's own thread), never the control loop.
// Not real-time: it allocates and may block on a socket.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

struct mg_context;
struct mg_connection;

namespace selfmotion::viewer {

// Starts a civetweb server listening on `listen` ("address:port") with `config` (name, value
// pairs ending in nullptr, `listening_ports` among them) and `user_data` for its callbacks;
// throws with civetweb's reason when it cannot listen. The caller mg_stop()s the context and
// calls mg_exit_library() when done; on a throw nothing is left to release.
mg_context* start_civetweb(const std::string& listen, const char** config, void* user_data);

class WebServer {
 public:
  struct Options {
    std::string address = "127.0.0.1";
    int port = 0;
    std::string root;  // folder with index.html
  };
  // Messages the page sends (text frames), called on a civetweb thread.
  using MessageHandler = std::function<void(const std::string&)>;

  // Starts listening; throws std::runtime_error ("cannot listen on A:P: ...").
  WebServer(const Options& options, MessageHandler on_message);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Sends `greeting()` to each client that connected since the last call (then it is a client
  // like the others), and `text` to every client. Returns how many clients got `text`.
  int broadcast(const std::string& text, const std::function<std::string()>& greeting);
  // Sends to every greeted client only (e.g. a history after a seek).
  void send_all(const std::string& text);

  int client_count() const;
  std::uint64_t frames_sent() const { return frames_sent_.load(); }
  std::uint64_t clients_seen() const { return clients_seen_.load(); }

 private:
  static int on_connect(const mg_connection* conn, void* self);
  static void on_ready(mg_connection* conn, void* self);
  static int on_data(mg_connection* conn, int bits, char* data, std::size_t len, void* self);
  static void on_close(const mg_connection* conn, void* self);
  bool send(mg_connection* conn, const std::string& text);

  MessageHandler on_message_;
  mg_context* ctx_ = nullptr;
  mutable std::mutex mutex_;
  std::vector<mg_connection*> fresh_;    // ready, not yet greeted
  std::vector<mg_connection*> clients_;  // greeted
  std::atomic<std::uint64_t> frames_sent_{0};
  std::atomic<std::uint64_t> clients_seen_{0};
};

}  // namespace selfmotion::viewer
