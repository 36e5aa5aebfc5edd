# rotometer study server. Build: docker build -t rotometer .
# Run:   docker compose up   (see docker-compose.yml and docs/server.md)
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p rotometer-server --bin rotometer && mkdir -p web-static

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home /data rotometer && mkdir -p /data && chown rotometer /data
COPY --from=build /src/target/release/rotometer /usr/local/bin/rotometer
COPY --from=build /src/web-static /srv/web-static
USER rotometer
ENV ROTOMETER_BIND=0.0.0.0:8080 \
    ROTOMETER_DATA_DIR=/data \
    ROTOMETER_WEB_DIR=/srv/web-static \
    ROTOMETER_LOG_FORMAT=json
VOLUME ["/data"]
EXPOSE 8080
STOPSIGNAL SIGTERM
ENTRYPOINT ["rotometer"]
CMD ["serve"]
