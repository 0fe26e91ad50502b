// A gazecast.v1 client for Node: the contract loaded from proto/ at run time with
// @grpc/proto-loader (field names as in the .proto, enums as their names, int64 as numbers),
// and every call carrying the world's token and its id (the routing key a router hashes on).
import grpc from '@grpc/grpc-js';
import protoLoader from '@grpc/proto-loader';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

// FRAME_ENCODING_COMPACT streams: the decoder of the gazecast-client package, which the
// viewer uses too (its compact.js alone: the package's index also loads the browser parts).
export { CompactDecoder, ENUMS } from 'gazecast-client/compact.js';

const protoRoot = join(dirname(fileURLToPath(import.meta.url)), '..', '..', 'proto');

const definition = protoLoader.loadSync('gazecast/v1/service.proto', {
  includeDirs: [protoRoot],
  keepCase: true,
  longs: Number,
  enums: String,
  defaults: true,
  oneofs: true,
});
const { Gazecast } = grpc.loadPackageDefinition(definition).gazecast.v1;

export function connect(address, token, world, { timeoutMs = 10000 } = {}) {
  const stub = new Gazecast(address, grpc.credentials.createInsecure());
  const metadata = () => {
    const m = new grpc.Metadata();
    if (token) m.set('authorization', `Bearer ${token}`);
    if (world) m.set('x-gazecast-world', world);
    return m;
  };
  return {
    // A unary call as a promise; a failed call rejects with the gRPC error (code, details).
    call(method, request) {
      return new Promise((resolve, reject) => {
        stub[method](request, metadata(), { deadline: Date.now() + timeoutMs }, (error, reply) =>
          error ? reject(error) : resolve(reply),
        );
      });
    },
    // A StreamSnapshots client stream: write(StreamSnapshotsRequest) as often as needed;
    // `done(error)` once it ends (null when the server closed it cleanly).
    streamSnapshots(done) {
      return stub.StreamSnapshots(metadata(), (error) => done(error ?? null));
    },
    // The Watch server stream: 'data' per WatchResponse, 'error' / 'end' when it stops.
    watch(request) {
      return stub.Watch(request, metadata());
    },
    close() {
      stub.close();
    },
  };
}
