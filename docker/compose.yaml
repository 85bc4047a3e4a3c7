services:
  guk:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    volumes:
      - ../out:/work/out
