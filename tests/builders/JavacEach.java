// Compile Java sources in one JVM, each as `javac FLAG... -d CLASSES SOURCE` would: tests/test_fix.py
// builds the 24 conventions' fixes of a form at once (one JVM start, the compiler warm after the first).
//
//   java JavacEach.java FLAG... -- CLASSES SOURCE [CLASSES SOURCE ...]
//
// Prints, for each pair, a line "=== STATUS SOURCE" (javac's exit status) and then javac's output.
import java.io.ByteArrayOutputStream;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import javax.tools.JavaCompiler;
import javax.tools.ToolProvider;

public final class JavacEach {
    private JavacEach() {}

    public static void main(String[] args) {
        JavaCompiler javac = ToolProvider.getSystemJavaCompiler();
        int split = Arrays.asList(args).indexOf("--");
        List<String> flags = Arrays.asList(args).subList(0, split);
        int failed = 0;
        for (int k = split + 1; k + 1 < args.length; k += 2) {
            List<String> argv = new ArrayList<>(flags);
            argv.addAll(List.of("-d", args[k], args[k + 1]));
            ByteArrayOutputStream text = new ByteArrayOutputStream();
            PrintStream out = new PrintStream(text, true, StandardCharsets.UTF_8);
            int status = javac.run(null, out, out, argv.toArray(new String[0]));
            failed += status == 0 ? 0 : 1;
            System.out.println("=== " + status + " " + args[k + 1]);
            System.out.print(text.toString(StandardCharsets.UTF_8));
        }
        System.exit(failed == 0 ? 0 : 1);
    }
}
