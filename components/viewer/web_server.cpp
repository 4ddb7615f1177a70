#include "web_server.hpp"

#include <civetweb.h>

#include <algorithm>
#include <stdexcept>

namespace selfmotion::viewer {

mg_context* start_civetweb(const std::string& listen, const char** config, void* user_data) {
  mg_init_library(0);
  mg_callbacks callbacks{};
  char error[256] = {0};
  mg_init_data init{};
  init.callbacks = &callbacks;
  init.user_data = user_data;
  init.configuration_options = config;
  mg_error_data err{};
  err.text = error;
  err.text_buffer_size = sizeof(error);
  mg_context* ctx = mg_start2(&init, &err);
  if (!ctx) {
    mg_exit_library();
    throw std::runtime_error("cannot listen on " + listen + ": " + (error[0] ? error : "civetweb failed to start"));
  }
  return ctx;
}

WebServer::WebServer(const Options& options, MessageHandler on_message) : on_message_(std::move(on_message)) {
  const std::string listen = options.address + ":" + std::to_string(options.port);
  // Few threads: a handful of browser tabs, each holding one WebSocket worker.
  const char* config[] = {"listening_ports", listen.c_str(),       "document_root", options.root.c_str(),
                          "num_threads",     "8",                  "enable_directory_listing", "no",
                          "enable_keep_alive", "yes",              "websocket_timeout_ms", "3600000",
                          nullptr};
  ctx_ = start_civetweb(listen, config, this);
  mg_set_websocket_handler(ctx_, "/ws", &WebServer::on_connect, &WebServer::on_ready, &WebServer::on_data,
                           &WebServer::on_close, this);
}

WebServer::~WebServer() {
  if (ctx_) mg_stop(ctx_);
  mg_exit_library();
}

int WebServer::on_connect(const mg_connection*, void*) { return 0; }  // 0: accept

void WebServer::on_ready(mg_connection* conn, void* self) {
  auto* s = static_cast<WebServer*>(self);
  std::lock_guard<std::mutex> lock(s->mutex_);
  s->fresh_.push_back(conn);
  s->clients_seen_.fetch_add(1);
}

int WebServer::on_data(mg_connection*, int bits, char* data, std::size_t len, void* self) {
  const int opcode = bits & 0x0f;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
  if (opcode == MG_WEBSOCKET_OPCODE_TEXT) static_cast<WebServer*>(self)->on_message_(std::string(data, len));
  return 1;
}

void WebServer::on_close(const mg_connection* conn, void* self) {
  auto* s = static_cast<WebServer*>(self);
  std::lock_guard<std::mutex> lock(s->mutex_);
  std::erase(s->fresh_, conn);
  std::erase(s->clients_, conn);
}

bool WebServer::send(mg_connection* conn, const std::string& text) {
  return mg_websocket_write(conn, MG_WEBSOCKET_OPCODE_TEXT, text.data(), text.size()) > 0;
}

int WebServer::broadcast(const std::string& text, const std::function<std::string()>& greeting) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!fresh_.empty()) {
    const std::string hello = greeting();
    for (mg_connection* c : fresh_) {
      if (send(c, hello)) clients_.push_back(c);
    }
    fresh_.clear();
  }
  int sent = 0;
  for (mg_connection* c : clients_) sent += send(c, text) ? 1 : 0;
  if (sent > 0) frames_sent_.fetch_add(1);
  return sent;
}

void WebServer::send_all(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (mg_connection* c : clients_) send(c, text);
}

int WebServer::client_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(clients_.size() + fresh_.size());
}

}  // namespace selfmotion::viewer
