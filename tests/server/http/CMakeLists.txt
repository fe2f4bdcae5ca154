checkout_add_test(http_server_test SOURCES server_test.cc LIBS checkout_http)
checkout_add_test(http_api_test SOURCES api_test.cc LIBS checkout_http)
checkout_add_test(http_websocket_test SOURCES websocket_test.cc LIBS checkout_http)
checkout_add_test(http_router_test SOURCES router_test.cc LIBS checkout_http)
