# checkout_http: the Beast HTTP + WebSocket server. Depends only on its own
# backend interface (api_backend.h); checkoutd's main adapts ledger and lanes.
add_library(checkout_http STATIC
  api_backend.cc
  api_routes.cc
  auth.cc
  http_session.cc
  json_codec.cc
  listener.cc
  metrics.cc
  openapi.cc
  problem.cc
  response_cache.cc
  router.cc
  server.cc
  server_context.cc
  static_files.cc
  websocket_session.cc)
target_include_directories(checkout_http PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(checkout_http PUBLIC Boost::boost nlohmann_json::nlohmann_json Threads::Threads)
